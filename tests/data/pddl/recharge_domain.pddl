; Written for drake_mapp's tests: a recharge-to-full action whose effect uses ?duration (the construct
; of IPC-2002 rovers that UP 1.3's reader refuses), with :numeric-fluents and a metric over fluents.
(define (domain courier)
  (:requirements :typing :durative-actions :numeric-fluents)
  (:types drone site)
  (:predicates (at ?d - drone ?s - site) (dock ?s - site) (link ?a ?b - site) (visited ?s - site))
  (:functions (energy ?d - drone) (capacity ?d - drone) (charge-rate ?d - drone) (hop-cost) (used))
  (:durative-action fly
   :parameters (?d - drone ?from ?to - site)
   :duration (= ?duration 4)
   :condition (and (at start (at ?d ?from)) (at start (link ?from ?to)) (at start (>= (energy ?d) (hop-cost))))
   :effect (and (at start (not (at ?d ?from))) (at start (decrease (energy ?d) (hop-cost)))
                (at end (at ?d ?to)) (at end (visited ?to)) (at end (increase (used) (hop-cost)))))
  (:durative-action recharge
   :parameters (?d - drone ?s - site)
   :duration (= ?duration (/ (- (capacity ?d) (energy ?d)) (charge-rate ?d)))
   :condition (and (at start (at ?d ?s)) (at start (dock ?s)) (at start (< (energy ?d) (capacity ?d)))
                   (over all (at ?d ?s)))
   :effect (at end (increase (energy ?d) (* ?duration (charge-rate ?d))))))
