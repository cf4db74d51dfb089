; A small domain with the shape of IPC temporal-machine-shop: a firing gives (ready ?k) over its interval only,
; so baking and firing a pair need concurrency; join and fire-pair exist for every pair of pieces, and the
; goal names two pairs. glaze needs glazer-on, which switch-on makes from what nothing makes (so it is not a
; static fact, and only reachability drops glaze); crack makes what join needs false; mend undoes it.
(define (domain kiln-pairs)
  (:requirements :strips :typing :durative-actions :negative-preconditions)
  (:types piece kiln)
  (:predicates (energy) (plugged) (glazer-on) (ready ?k - kiln) (baked ?p - piece) (cracked ?p - piece)
               (joined ?a - piece ?b - piece) (fired ?a - piece ?b - piece))
  (:durative-action fire
    :parameters (?k - kiln)
    :duration (= ?duration 10)
    :condition (over all (energy))
    :effect (and (at start (ready ?k)) (at end (not (ready ?k)))))
  (:durative-action bake
    :parameters (?p - piece ?k - kiln)
    :duration (= ?duration 4)
    :condition (over all (ready ?k))
    :effect (at end (baked ?p)))
  (:durative-action glaze
    :parameters (?p - piece)
    :duration (= ?duration 1)
    :condition (at start (glazer-on))
    :effect (at end (baked ?p)))
  (:durative-action switch-on
    :parameters ()
    :duration (= ?duration 1)
    :condition (at start (plugged))
    :effect (at end (glazer-on)))
  (:durative-action crack
    :parameters (?p - piece)
    :duration (= ?duration 1)
    :condition (at start (energy))
    :effect (at end (cracked ?p)))
  (:durative-action mend
    :parameters (?p - piece)
    :duration (= ?duration 1)
    :condition (at start (energy))
    :effect (at end (not (cracked ?p))))
  (:durative-action join
    :parameters (?a - piece ?b - piece)
    :duration (= ?duration 1)
    :condition (and (over all (baked ?a)) (over all (baked ?b))
                    (at start (not (cracked ?a))) (at start (not (cracked ?b))))
    :effect (at end (joined ?a ?b)))
  (:durative-action fire-pair
    :parameters (?a - piece ?b - piece ?k - kiln)
    :duration (= ?duration 2)
    :condition (and (over all (ready ?k)) (over all (joined ?a ?b)))
    :effect (at end (fired ?a ?b)))
)
