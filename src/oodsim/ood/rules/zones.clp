;;; zones.clp -- the lake's maneuvering zones: where to turn when the shore is near.
;;;
;;; Zone rules assert a `proposal` (logical on shore-near); shoreline.clp decides whether to take
;;; it.  Zones I-III (open water): heading + centre relative bearing / zone-divisor (the seed's
;;; deliberately partial turn).  Zones IV-V (the channel): steer straight at a beacon, D when the
;;; heading is in beacon-d-from..beacon-d-to (340-160), else F.  Priority ?*zone* is free for
;;; zone or box rules that act on their own.  A proposal's why is made only when a shore rule's
;;; intent that takes it becomes an order (why-fn, why-args): these rules re-fire whenever the ship
;;; fact changes.

(deffunction why-zone-centre "Why of a zone I-III proposal." (?z ?rb ?tu)
  (format nil "zone %s centre %s° rel, turn %d° %s" ?z (fmt-deg ?rb) (integer (round (abs ?tu)))
          (if (>= ?tu 0.0) then "right" else "left")))

(deffunction why-zone-beacon "Why of a channel (zones IV-V) proposal." (?z ?b ?h ?bb)
  (format nil "zone %s channel, heading %s → beacon %s bears %s" ?z (fmt-deg ?h) ?b (fmt-deg ?bb)))

(defrule zone-open-water-propose-centre
  "Zones I-III: turn a third (zone-divisor) of the way toward the zone's centre, at least ?*alter*."
  (declare (salience ?*assess*))
  (logical (shore-near (own ?o))
           (zone (own ?o) (name ?z&I|II|III) (center-rel-bearing ?rb))
           (ship (id ?o) (heading ?h)))
  =>
  (bind ?tu (/ (norm180 ?rb) ?*zone-divisor*))
  ;; beyond the seed: never less than a readily apparent alteration (Rule 8), toward the centre
  (if (< (abs ?tu) ?*alter*) then (bind ?tu (* (if (>= ?rb 0.0) then 1.0 else -1.0) ?*alter*)))
  (assert (proposal (own ?o) (heading (norm360 (+ ?h ?tu))) (turn ?tu) (trusted no)
                    (rule zone-open-water-propose-centre)
                    (why-fn why-zone-centre) (why-args ?z ?rb ?tu))))

(defrule zone-channel-propose-beacon-d
  "Zones IV-V, heading from beacon-d-from to beacon-d-to (340-160): steer at beacon D."
  (declare (salience ?*assess*))
  (logical (shore-near (own ?o))
           (zone (own ?o) (name ?z&IV|V) (beacon-d-true-bearing ?bd))
           (ship (id ?o) (heading ?h))
           (test (in-sector ?h ?*beacon-d-from* ?*beacon-d-to*)))  ; (a test CE: run after the joins)
  =>
  (assert (proposal (own ?o) (heading (norm360 ?bd)) (turn (angle-diff ?bd ?h)) (trusted yes)
                    (rule zone-channel-propose-beacon-d)
                    (why-fn why-zone-beacon) (why-args ?z D ?h ?bd))))

(defrule zone-channel-propose-beacon-f
  "Zones IV-V, any other heading: steer at beacon F."
  (declare (salience ?*assess*))
  (logical (shore-near (own ?o))
           (zone (own ?o) (name ?z&IV|V) (beacon-f-true-bearing ?bf))
           (ship (id ?o) (heading ?h))
           (test (not (in-sector ?h ?*beacon-d-from* ?*beacon-d-to*))))
  =>
  (assert (proposal (own ?o) (heading (norm360 ?bf)) (turn (angle-diff ?bf ?h)) (trusted yes)
                    (rule zone-channel-propose-beacon-f)
                    (why-fn why-zone-beacon) (why-args ?z F ?h ?bf))))
