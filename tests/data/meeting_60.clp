; A user rule file for the tests: replaces the built-in colreg-meeting-detect by name.
(defrule colreg-meeting-detect
  "Meeting: this user turns 60 to starboard."
  (declare (salience ?*assess*))
  (risk (own ?o) (other ?c))
  (contact (own ?o) (other ?c) (rel-bearing ?rb&:(near-ahead ?rb ?*meet-sector*))
           (target-angle ?ta&:(near-ahead ?ta ?*meet-sector*)))
  (ship (id ?o) (ordered-heading ?oh) (ordered-speed ?os))
  (not (encounter (own ?o) (other ?c)))
  =>
  (assert (encounter (own ?o) (other ?c) (situation meeting) (role give-way) (action steer)
                     (base-heading ?oh) (base-speed ?os) (speed ?os) (course (norm360 (+ ?oh 60)))
                     (alter 60.0) (intent "user turn") (aim "") (rules colreg-meeting-detect))))
