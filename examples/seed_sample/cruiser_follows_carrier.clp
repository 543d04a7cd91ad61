;;; cruiser_follows_carrier.clp -- the seed thesis's first sample program, redone for oodsim.
;;;
;;; The cruiser steers the carrier's true bearing + 30 degrees; the carrier holds her course and
;;; speed (no rule gives her an order).  Run it on the templates alone:
;;;     oodsim run examples/seed_sample/scenario.toml --no-builtin-rules
;;; Facts in: `ship` (own ship) and `contact` (the carrier seen from the cruiser).  Order out: an
;;; `order` fact, read and retracted by Python every decision cycle.

(defglobal
  ?*follow-offset* = 30.0     ; deg: steer the carrier's true bearing plus this
  ?*follow-deadband* = 1.0)   ; deg: no new order while the ordered heading is this close

(defrule seed-cruiser-steer-carrier-bearing
  "The cruiser steers the carrier's true bearing + 30 (the seed's first sample program)."
  (ship (id ?o) (class CG) (ordered-heading ?oh))
  (contact (own ?o) (other ?c) (other-class CV) (true-bearing ?tb) (range ?r))
  (test (> (abs (angle-diff (+ ?tb ?*follow-offset*) ?oh)) ?*follow-deadband*))
  =>
  (bind ?h (norm360 (+ ?tb ?*follow-offset*)))
  (assert (order (ship ?o) (heading ?h) (rule seed-cruiser-steer-carrier-bearing)
                 (why (format nil "%s bears %s, %s yd → steer %s (bearing + %d°)"
                              ?c (fmt-deg ?tb) (fmt-yd ?r) (fmt-deg ?h) (integer ?*follow-offset*))))))
