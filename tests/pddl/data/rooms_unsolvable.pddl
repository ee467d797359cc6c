(define (problem nowhere) (:domain rooms)
  (:objects r1 r2 - room l1 - lamp)
  (:init (at r1) (door r1 main) (door main r1) (in l1 r2))
  (:goal (lit l1)))
