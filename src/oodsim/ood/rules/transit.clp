;;; transit.clp -- the mission (open water): steer for the goal, slow down near it, stop there.
;;; Lowest priority (?*transit*): any other concern outranks it.

(defrule transit-goal-steer
  "Far from the goal: steer its true bearing at the ordered speed."
  (declare (salience ?*transit*))
  (logical (ship (id ?o) (has-goal yes) (heading ?h) (ordered-heading ?oh) (goal-x ?gx) (goal-y ?gy)
                 (goal-bearing ?gb) (goal-range ?gr&:(>= ?gr ?*goal-slow-range*)))
           (not (arrived (own ?o) (goal-x ?gx) (goal-y ?gy))))
  =>
  (assert (intent (own ?o) (level ?*transit*) (heading (steer-or-keep ?h ?oh ?gb))
                  (rules transit-goal-steer)
                  (why (format nil "transit: goal bears %s, %s yd → steer %s"
                               (fmt-deg ?gb) (fmt-yd ?gr) (fmt-deg ?gb))))))

(defrule transit-goal-near-slow
  "Inside goal-slow-range: keep steering for the goal at no more than goal-slow-speed."
  (declare (salience ?*transit*))
  (logical (ship (id ?o) (has-goal yes) (heading ?h) (ordered-heading ?oh) (ordered-speed ?os)
                 (goal-x ?gx) (goal-y ?gy) (goal-bearing ?gb)
                 (goal-range ?gr&:(< ?gr ?*goal-slow-range*)))
           (not (arrived (own ?o) (goal-x ?gx) (goal-y ?gy))))
  =>
  (bind ?s (min ?os ?*goal-slow-speed*))
  (assert (intent (own ?o) (level ?*transit*) (heading (steer-or-keep ?h ?oh ?gb)) (speed ?s)
                  (rules transit-goal-near-slow)
                  (why (format nil "transit: goal bears %s, %s yd → steer %s, slow to %s kt"
                               (fmt-deg ?gb) (fmt-yd ?gr) (fmt-deg ?gb) (fmt-kt ?s))))))

(defrule transit-goal-arrive-flag
  "Inside goal-arrive of the goal: arrived."
  (declare (salience ?*assess*))
  (ship (id ?o) (has-goal yes) (goal-x ?gx) (goal-y ?gy) (goal-range ?gr&:(< ?gr ?*goal-arrive*)))
  (not (arrived (own ?o) (goal-x ?gx) (goal-y ?gy)))
  =>
  (assert (arrived (own ?o) (goal-x ?gx) (goal-y ?gy))))

(defrule transit-goal-arrived-stop
  "At the goal: stop engines and keep the heading."
  (declare (salience ?*transit*))
  (logical (ship (id ?o) (has-goal yes) (goal-x ?gx) (goal-y ?gy) (goal-range ?gr))
           (arrived (own ?o) (goal-x ?gx) (goal-y ?gy)))
  =>
  (assert (intent (own ?o) (level ?*transit*) (speed 0.0) (rules transit-goal-arrive-flag transit-goal-arrived-stop)
                  (why (format nil "transit: at the goal (%s yd) → stop" (fmt-yd ?gr))))))

(defrule transit-goal-changed-forget
  "The goal moved (or was dropped): forget the arrival."
  (declare (salience ?*assess*))
  ?a <- (arrived (own ?o) (goal-x ?ax) (goal-y ?ay))
  (ship (id ?o) (has-goal ?g) (goal-x ?gx) (goal-y ?gy))
  (test (or (eq ?g no) (<> ?gx ?ax) (<> ?gy ?ay)))
  =>
  (retract ?a))
