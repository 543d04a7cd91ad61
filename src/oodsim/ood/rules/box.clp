;;; box.clp -- the box world ("Gonzo station", seed thesis ch. VI D): stay inside the operating area.
;;;
;;; Python tells each ship and helicopter which edge box it is in (`box` facts: cell none or one of
;;; the eight boxes, with the helicopter's boxes deeper, ?*box-helo-margin* instead of ?*box-margin*).
;;; In an edge box whose inward heading (box-cell) is more than box-tolerance from the ordered heading,
;;; `box-edge-turn-left` concludes a left turn back toward the centre (`box-turn`); ships take it as an
;;; intent at ?*zone*, helicopters in helo.clp.  Collision avoidance (the seed's crude table by
;;; relative bearing and range, or COLREG with avoidance = "colreg") outranks it at ?*collision*.

(deffacts box-cells "The eight edge boxes, numbered clockwise from the north-west corner as the seed's
  eight rules; inward = the heading that points back across the area."
  (box-cell (cell NW) (number 1) (inward 135.0))
  (box-cell (cell N) (number 2) (inward 180.0))
  (box-cell (cell NE) (number 3) (inward 225.0))
  (box-cell (cell E) (number 4) (inward 270.0))
  (box-cell (cell SE) (number 5) (inward 315.0))
  (box-cell (cell S) (number 6) (inward 0.0))
  (box-cell (cell SW) (number 7) (inward 45.0))
  (box-cell (cell W) (number 8) (inward 90.0)))

(deffacts box-collision-table "The seed's crude collision table: the nearer the bow, the farther out
  the flag is raised.  The seed gives 340-350 rel inside 230 yd and 290-310 inside 170 yd (ratio 0.74);
  the base range is ?*box-collision-range* (realistic for 15-20 kt ships), the other rows interpolate
  and mirror them to starboard."
  (box-collision-sector (from 340.0) (to 20.0) (factor 1.0))
  (box-collision-sector (from 310.0) (to 340.0) (factor 0.87))
  (box-collision-sector (from 20.0) (to 50.0) (factor 0.87))
  (box-collision-sector (from 290.0) (to 310.0) (factor 0.74))
  (box-collision-sector (from 50.0) (to 70.0) (factor 0.74))
  (box-collision-sector (from 250.0) (to 290.0) (factor 0.5))
  (box-collision-sector (from 70.0) (to 110.0) (factor 0.5)))

(deffunction box-left-heading "Heading to order for a left turn from ?h toward ?in: ?in when the left
  turn is at most box-max-left, else box-max-left now (the next stage follows); the ordered ?oh while
  the ship is already turning left."
  (?h ?oh ?in)
  (if (= (turn-dir ?h ?oh) -1) then (return ?oh))
  (if (<= (norm360 (- ?h ?in)) ?*box-max-left*) then ?in else (norm360 (- ?h ?*box-max-left*))))

;;; ---------------------------------------------------------------- station keeping
(defrule box-edge-turn-left
  "In an edge box, ordered heading more than box-tolerance off the inward heading: turn left
   toward the centre (the seed's eight box rules as one rule over the box-cell table)."
  (declare (salience ?*assess*))
  (logical (box (own ?o) (kind ?k) (cell ?c&~none) (heading ?h) (ordered-heading ?oh))
           (box-cell (cell ?c) (number ?n) (inward ?in)))
  (test (> (abs (angle-diff ?in ?oh)) ?*box-tolerance*))
  =>
  (bind ?new (box-left-heading ?h ?oh ?in))
  (assert (box-turn (own ?o) (cell ?c) (heading ?new) (rule box-edge-turn-left)
                    (why (format nil "box %d (%s edge): heading %s, centre lies %s → turn left to %s"
                                 ?n ?c (fmt-deg ?h) (fmt-deg ?in) (fmt-deg ?new))))))

(defrule box-ship-steer
  "A ship takes her edge box's turn as an intent at the zone level."
  (declare (salience ?*zone*))
  (logical (box-turn (own ?o) (heading ?hd) (rule ?r) (why ?w))
           (ship (id ?o)))
  =>
  (assert (intent (own ?o) (level ?*zone*) (heading ?hd) (rules ?r box-ship-steer) (why ?w))))

;;; ---------------------------------------------------------------- the crude collision table
(defrule box-collision-table-flag
  "A closing contact inside the table's range for her relative bearing raises the collision flag
   (beyond the seed: only while closing, TCPA >= 0)."
  (declare (salience ?*assess*))
  (logical (contact (own ?o) (other ?c) (range ?r) (rel-bearing ?rb) (tcpa ?tc&:(>= ?tc 0.0)))
           (box-collision-sector (from ?f) (to ?to) (factor ?k)))
  (test (> ?*box-table* 0.5))
  (test (and (in-sector ?rb ?f ?to) (< ?r (* ?k ?*box-collision-range*))))
  =>
  (assert (box-collision (own ?o) (other ?c))))

(defrule box-collision-turn-away
  "Collision flag: turn away from her (seed): box-avoid-turn to starboard when she is on the port
   side, to port when she is on the starboard side; once that turn is done, again while flagged."
  (declare (salience ?*collision*))
  (logical (box-collision (own ?o) (other ?c))
           (contact (own ?o) (other ?c) (range ?r) (rel-bearing ?rb))
           (ship (id ?o) (heading ?h) (ordered-heading ?oh)))
  =>
  (bind ?port (> ?rb 180.0))
  (bind ?hd (norm360 (if ?port then (+ ?h ?*box-avoid-turn*) else (- ?h ?*box-avoid-turn*))))
  (assert (intent (own ?o) (level ?*collision*) (rank ?r) (heading (steer-or-keep ?h ?oh ?hd))
                  (rules box-collision-table-flag box-collision-turn-away)
                  (why (format nil "collision table: %s bearing %s° rel, %s yd → turn %s to %s"
                               ?c (fmt-deg ?rb) (fmt-yd ?r) (if ?port then "to starboard" else "to port")
                               (fmt-deg ?hd))))))
