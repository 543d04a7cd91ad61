;;; air.clp -- orders for air entities (helicopters, missiles): the air-intent -> air-order step.
;;;
;;; Loaded before helo.clp and missile.clp.  Like ood-select-intent for ships: after every other rule
;;; has fired, the highest air-intent of each entity (then the smallest rank) becomes its one air-order;
;;; Python reads them with ood-take-air and drops those that change nothing.

(defrule air-intent-select-order
  "The highest air-intent (then the smallest rank) of each air entity becomes its air-order;
   Python drops one that changes nothing."
  (declare (salience ?*select*))
  (air-intent (own ?o) (level ?l) (rank ?k) (heading ?h) (speed ?s) (altitude ?a) (pitch ?p)
              (turn-rate ?tr) (pitch-rate ?pr) (mode ?m) (on ?on) (rules $?r) (why ?w))
  (not (air-intent (own ?o) (level ?l2&:(> ?l2 ?l))))
  (not (air-intent (own ?o) (level ?l) (rank ?k2&:(< ?k2 ?k))))
  (not (air-order (own ?o)))
  =>
  (assert (air-order (own ?o) (level ?l) (heading ?h) (speed ?s) (altitude ?a) (pitch ?p) (turn-rate ?tr)
                     (pitch-rate ?pr) (mode ?m) (on ?on) (rules ?r) (why ?w))))
