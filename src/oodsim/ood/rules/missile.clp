;;; missile.clp -- the SAM's control rules (seed thesis ch. VI G): fire, then heading and pitch rules.
;;;
;;; A `fire` command on a ship with `threat` facts (hostile air entities it sees) asserts a `launch`:
;;; at the named target, or the nearest when none is named.  After the vertical boost (Python's
;;; dynamics, 40 yd at pitch 90), the heading rule sets the short way to the target's bearing
;;; (delta = bearing - heading mod 360; <= 180 right, else left), the pitch rule the way to its
;;; elevation, and one of the four flight rules steers at the target's present bearing and elevation
;;; (tail chase).  With ?*missile-pn* = 1, proportional navigation takes over once the flight path is
;;; within missile-pn-capture of the line of sight: turn rates = N x line-of-sight rates.

;;; ---------------------------------------------------------------- fire
(defrule missile-fire-at-target
  "Fire at the named target."
  (declare (salience ?*assess*))
  ?c <- (command (entity ?s) (order fire) (on ?tg&~nil))
  (threat (own ?s) (other ?tg) (range ?r) (bearing ?b))
  =>
  (retract ?c)
  (assert (launch (shooter ?s) (target ?tg) (rules missile-fire-at-target)
                  (why (format nil "fire: %s bears %s, %s yd" ?tg (fmt-deg ?b) (fmt-yd ?r))))))

(defrule missile-fire-at-nearest
  "Fire with no target named: the nearest hostile."
  (declare (salience ?*assess*))
  ?c <- (command (entity ?s) (order fire) (on nil))
  (threat (own ?s) (other ?tg) (range ?r) (bearing ?b))
  (not (threat (own ?s) (range ?r2&:(< ?r2 ?r))))
  =>
  (retract ?c)
  (assert (launch (shooter ?s) (target ?tg) (rules missile-fire-at-nearest)
                  (why (format nil "fire: nearest hostile %s bears %s, %s yd" ?tg (fmt-deg ?b) (fmt-yd ?r))))))

(defrule missile-fire-refuse
  "A fire command with no such target (or no hostile at all): refused."
  (declare (salience (- ?*assess* 10)))
  ?c <- (command (entity ?s) (order fire) (on ?tg))
  =>
  (retract ?c)
  (assert (notice (entity ?s) (kind refused) (why (format nil "fire: no hostile target %s" ?tg)))))

;;; ---------------------------------------------------------------- heading and pitch rules
(defrule missile-heading-turn-right
  "delta-head = bearing - heading mod 360 at most 180: turn right."
  (declare (salience ?*assess*))
  (logical (missile (id ?m) (phase guided) (heading ?h) (target-bearing ?b)))
  (test (<= (norm360 (- ?b ?h)) 180.0))
  =>
  (assert (missile-turn (own ?m) (dir right) (delta (norm360 (- ?b ?h))))))

(defrule missile-heading-turn-left
  "delta-head over 180: turn left (the short way)."
  (declare (salience ?*assess*))
  (logical (missile (id ?m) (phase guided) (heading ?h) (target-bearing ?b)))
  (test (> (norm360 (- ?b ?h)) 180.0))
  =>
  (assert (missile-turn (own ?m) (dir left) (delta (norm360 (- ?b ?h))))))

(defrule missile-pitch-increment
  "Target elevation at or above the pitch: pitch up."
  (declare (salience ?*assess*))
  (logical (missile (id ?m) (phase guided) (pitch ?p) (target-elevation ?e&:(>= ?e ?p))))
  =>
  (assert (missile-pitch (own ?m) (dir up) (delta (- ?e ?p)))))

(defrule missile-pitch-decrement
  "Target elevation below the pitch: pitch down."
  (declare (salience ?*assess*))
  (logical (missile (id ?m) (phase guided) (pitch ?p) (target-elevation ?e&:(< ?e ?p))))
  =>
  (assert (missile-pitch (own ?m) (dir down) (delta (- ?e ?p)))))

;;; ---------------------------------------------------------------- the four flight rules (tail chase)
(deffunction missile-why "One line: the combination and the geometry."
  (?turn ?dh ?pitch ?dp ?tg ?b ?e ?r)
  (format nil "missile: turn %s %.1f°, pitch %s %.1f° → steer %s, elevation %.1f° (%s at %s yd)"
          ?turn (if (> ?dh 180.0) then (- 360.0 ?dh) else ?dh) ?pitch (abs ?dp) (fmt-deg ?b) ?e ?tg (fmt-yd ?r)))

(defrule missile-fly-right-up
  "Turn right, increment pitch: steer at the target's bearing and elevation."
  (declare (salience ?*air*))
  (logical (missile-turn (own ?m) (dir right) (delta ?dh)) (missile-pitch (own ?m) (dir up) (delta ?dp))
           (missile (id ?m) (target ?tg) (target-bearing ?b) (target-elevation ?e) (target-range ?r)))
  =>
  (assert (air-intent (own ?m) (level ?*air*) (heading ?b) (pitch ?e)
                      (rules missile-heading-turn-right missile-pitch-increment missile-fly-right-up)
                      (why (missile-why right ?dh up ?dp ?tg ?b ?e ?r)))))

(defrule missile-fly-right-down
  "Turn right, decrement pitch."
  (declare (salience ?*air*))
  (logical (missile-turn (own ?m) (dir right) (delta ?dh)) (missile-pitch (own ?m) (dir down) (delta ?dp))
           (missile (id ?m) (target ?tg) (target-bearing ?b) (target-elevation ?e) (target-range ?r)))
  =>
  (assert (air-intent (own ?m) (level ?*air*) (heading ?b) (pitch ?e)
                      (rules missile-heading-turn-right missile-pitch-decrement missile-fly-right-down)
                      (why (missile-why right ?dh down ?dp ?tg ?b ?e ?r)))))

(defrule missile-fly-left-up
  "Turn left, increment pitch."
  (declare (salience ?*air*))
  (logical (missile-turn (own ?m) (dir left) (delta ?dh)) (missile-pitch (own ?m) (dir up) (delta ?dp))
           (missile (id ?m) (target ?tg) (target-bearing ?b) (target-elevation ?e) (target-range ?r)))
  =>
  (assert (air-intent (own ?m) (level ?*air*) (heading ?b) (pitch ?e)
                      (rules missile-heading-turn-left missile-pitch-increment missile-fly-left-up)
                      (why (missile-why left ?dh up ?dp ?tg ?b ?e ?r)))))

(defrule missile-fly-left-down
  "Turn left, decrement pitch."
  (declare (salience ?*air*))
  (logical (missile-turn (own ?m) (dir left) (delta ?dh)) (missile-pitch (own ?m) (dir down) (delta ?dp))
           (missile (id ?m) (target ?tg) (target-bearing ?b) (target-elevation ?e) (target-range ?r)))
  =>
  (assert (air-intent (own ?m) (level ?*air*) (heading ?b) (pitch ?e)
                      (rules missile-heading-turn-left missile-pitch-decrement missile-fly-left-down)
                      (why (missile-why left ?dh down ?dp ?tg ?b ?e ?r)))))

;;; ---------------------------------------------------------------- proportional navigation
(defrule missile-pn-engage-rates
  "PN selected and the flight path within missile-pn-capture of the line of sight: turn at N times
   the line-of-sight rates (outranks the tail chase)."
  (declare (salience ?*air*))
  (logical (missile (id ?m) (phase guided) (target ?tg) (los-off ?off&:(< ?off ?*missile-pn-capture*))
                    (bearing-rate ?bd) (elevation-rate ?ed) (target-range ?r) (closing ?vc)))
  (test (> ?*missile-pn* 0.5))
  =>
  (assert (air-intent (own ?m) (level (+ ?*air* 1)) (turn-rate (* ?*missile-nav-gain* ?bd))
                      (pitch-rate (* ?*missile-nav-gain* ?ed)) (rules missile-pn-engage-rates)
                      (why (format nil "missile PN: LOS rates %.2f/%.2f °/s, closing %s yd/s → N=%g (%s at %s yd)"
                                   ?bd ?ed (fmt-yd ?vc) ?*missile-nav-gain* ?tg (fmt-yd ?r))))))
