; a robot in rooms with lamps: type hierarchy, constants, negative preconditions, inequality
(define (domain rooms)
  (:requirements :strips :typing :negative-preconditions :equality)
  (:types room hall - place lamp)
  (:constants main - hall)
  (:predicates (at ?p - place) (door ?p - place ?q - place) (lit ?l - lamp) (in ?l - lamp ?p - place)
               (broken ?l - lamp))
  (:action go
    :parameters (?from - place ?to - place)
    :precondition (and (at ?from) (door ?from ?to) (not (= ?from ?to)))
    :effect (and (not (at ?from)) (at ?to)))
  (:action switch-on
    :parameters (?l - lamp ?p - place)
    :precondition (and (at ?p) (in ?l ?p) (not (lit ?l)) (not (broken ?l)))
    :effect (lit ?l))
  (:action repair
    :parameters (?l - lamp)
    :precondition (and (at main) (broken ?l))
    :effect (not (broken ?l))))
