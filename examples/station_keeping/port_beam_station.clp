;;; port_beam_station.clp -- keep station on a guide ship: 2,000 yd on her port beam.
;;;
;;; A `station` fact names the ship, her guide and the station (range from the guide, bearing
;;; relative to the guide's heading: 270 = port beam).  From the `contact` fact (range and true
;;; bearing to the guide, her heading and speed) the rule finds how far the ship is ahead of and
;;; outboard of her station, in the guide's frame, and orders
;;;     heading = guide heading - station-turn-gain * outboard error  (within +-station-max-turn)
;;;     speed   = guide speed   - station-speed-gain * ahead error    (0 .. max speed)
;;; Run it on the templates alone (the built-in COLREG rules would treat the guide as a hazard):
;;;     oodsim run examples/station_keeping/scenario.toml --no-builtin-rules

(deftemplate station "Keep station on a guide ship."
  (slot own (type SYMBOL))
  (slot guide (type SYMBOL))
  (slot range (type FLOAT) (default 2000.0))       ; yd from the guide
  (slot rel-bearing (type FLOAT) (default 270.0))) ; deg relative to the guide's heading

(deffacts station-assignment "CG-52 keeps station 2,000 yd on CV-63's port beam."
  (station (own CG-52) (guide CV-63) (range 2000.0) (rel-bearing 270.0)))

(defglobal
  ?*station-turn-gain* = 0.03    ; deg of heading per yd outboard (+) or inboard (-) of station
  ?*station-max-turn* = 30.0     ; deg: largest heading offset from the guide's heading
  ?*station-speed-gain* = 0.01   ; kt per yd ahead (+) or astern (-) of station
  ?*station-heading-band* = 1.0  ; deg: no new order for smaller heading changes ...
  ?*station-speed-band* = 0.25)  ; kt: ... or speed changes

(defrule station-keep-steer
  "Steer and set speed to close the station: guide's course and speed corrected by the error."
  (declare (salience ?*transit*))
  (logical (station (own ?o) (guide ?g) (range ?d) (rel-bearing ?sb))
           (ship (id ?o) (ordered-heading ?oh) (ordered-speed ?os) (max-speed ?vmax))
           (contact (own ?o) (other ?g) (range ?r) (true-bearing ?tb) (other-heading ?gh)
                    (other-speed ?gs)))
  =>
  ;; own ship seen from the guide, in the guide's frame (ahead, starboard), yd
  (bind ?a (deg-rad (- (+ ?tb 180.0) ?gh)))
  (bind ?s (deg-rad ?sb))
  (bind ?ahead (- (* ?r (cos ?a)) (* ?d (cos ?s))))
  (bind ?stbd (- (* ?r (sin ?a)) (* ?d (sin ?s))))
  ;; outboard = away from the guide across her track (port station: to port)
  (bind ?side (if (> (sin ?s) 0.0) then 1.0 else -1.0))
  (bind ?out (* ?side ?stbd))
  (bind ?off (max (- 0 ?*station-max-turn*) (min ?*station-max-turn* (* ?*station-turn-gain* ?out))))
  (bind ?h (norm360 (- ?gh (* ?side ?off))))
  (bind ?v (max 0.0 (min ?vmax (- ?gs (* ?*station-speed-gain* ?ahead)))))
  (if (or (> (abs (angle-diff ?h ?oh)) ?*station-heading-band*) (> (abs (- ?v ?os)) ?*station-speed-band*))
   then (assert (intent (own ?o) (level ?*transit*) (heading ?h) (speed ?v) (rules station-keep-steer)
                        (why (format nil "station on %s: %s yd %s, %s yd %s of station → steer %s at %s kt"
                                     ?g (fmt-yd (abs ?ahead)) (if (>= ?ahead 0) then "ahead" else "astern")
                                     (fmt-yd (abs ?out)) (if (>= ?out 0) then "outboard" else "inboard")
                                     (fmt-deg ?h) (fmt-kt ?v)))))))
