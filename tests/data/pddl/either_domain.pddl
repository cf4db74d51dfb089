; Written for drake_mapp's tests: an `either` type in a predicate and in an action parameter
; (the construct of IPC-2002 zenotravel that UP 1.3's reader refuses).
(define (domain ferry)
  (:requirements :typing :durative-actions :fluents)
  (:types person aircraft - vehicle_or_person
          vehicle_or_person city crate - object)
  (:predicates (at ?x - (either person aircraft crate) ?c - city)
               (in ?p - person ?a - aircraft)
               (checked ?x - (either person crate)))
  (:functions (distance ?a ?b - city) (speed ?a - aircraft))
  (:durative-action check
   :parameters (?x - (either person crate) ?c - city)
   :duration (= ?duration 1)
   :condition (at start (at ?x ?c))
   :effect (at end (checked ?x)))
  (:durative-action board
   :parameters (?p - person ?a - aircraft ?c - city)
   :duration (= ?duration 1)
   :condition (and (at start (at ?p ?c)) (at start (checked ?p)) (over all (at ?a ?c)))
   :effect (and (at start (not (at ?p ?c))) (at end (in ?p ?a))))
  (:durative-action debark
   :parameters (?p - person ?a - aircraft ?c - city)
   :duration (= ?duration 1)
   :condition (and (at start (in ?p ?a)) (over all (at ?a ?c)))
   :effect (and (at start (not (in ?p ?a))) (at end (at ?p ?c))))
  (:durative-action fly
   :parameters (?a - aircraft ?from ?to - city)
   :duration (= ?duration (/ (distance ?from ?to) (speed ?a)))
   :condition (at start (at ?a ?from))
   :effect (and (at start (not (at ?a ?from))) (at end (at ?a ?to)))))
