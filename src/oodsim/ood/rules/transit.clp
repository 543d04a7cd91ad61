;;; transit.clp -- the mission (open water): steer for the goal, slow down near it, stop there.
;;; Lowest priority (?*transit*): any other concern outranks it.

(deffunction slowing-closes "TRUE if slowing from ?os to goal-slow-speed on heading ?h brings the
  contact into risk of collision, with a CPA smaller than at ?os."
  (?rg ?tb ?xh ?xs ?h ?os)
  (bind ?slow (cpa-at ?rg ?tb ?xh ?xs ?h ?*goal-slow-speed*))
  (and (risk-at (nth$ 1 ?slow) (nth$ 2 ?slow))
       (< (nth$ 1 ?slow) (nth$ 1 (cpa-at ?rg ?tb ?xh ?xs ?h ?os)))))

(deffunction why-transit-steer "Why of steering for the goal (made only when the intent becomes an
  order: the rule below re-fires whenever the ship's fact changes)." (?gb ?gr)
  (format nil "transit: goal bears %s, %s yd → steer %s" (fmt-deg ?gb) (fmt-yd ?gr) (fmt-deg ?gb)))

(defrule transit-goal-steer
  "Far from the goal: steer its true bearing at the ordered speed."
  (declare (salience ?*transit*))
  (logical (ship (id ?o) (has-goal yes) (heading ?h) (ordered-heading ?oh) (goal-x ?gx) (goal-y ?gy)
                 (goal-bearing ?gb) (goal-range ?gr&:(>= ?gr ?*goal-slow-range*)))
           (not (arrived (own ?o) (goal-x ?gx) (goal-y ?gy))))
  =>
  (assert (intent (own ?o) (level ?*transit*) (heading (steer-or-keep ?h ?oh ?gb))
                  (rules transit-goal-steer) (why-fn why-transit-steer) (why-args ?gb ?gr))))

(defrule transit-goal-slow-risk-flag
  "Inside goal-slow-range, not yet slowed: at goal-slow-speed on the goal bearing this contact would
   come into risk of collision (CPA under cpa-risk, TCPA in (0, tcpa-act): closing), closer than at the
   present speed -- slowing down across the bow of a crossing vessel makes the close-quarters
   situation that keeping the speed avoids (Rules 7, 8 a, 17 a i)."
  (declare (salience ?*assess*))
  (logical (ship (id ?o) (has-goal yes) (ordered-speed ?os&:(> ?os ?*goal-slow-speed*))
                 (goal-bearing ?gb) (goal-range ?gr&:(< ?gr ?*goal-slow-range*)))
           (contact (own ?o) (other ?c) (range ?rg&:(< ?rg ?*act-range*)) (true-bearing ?tb)
                    (other-heading ?xh) (other-speed ?xs)))
  (test (slowing-closes ?rg ?tb ?xh ?xs ?gb ?os))
  =>
  (bind ?slow (cpa-at ?rg ?tb ?xh ?xs ?gb ?*goal-slow-speed*))
  (assert (slow-risk (own ?o) (other ?c) (cpa (nth$ 1 ?slow)) (tcpa (nth$ 2 ?slow))
                     (cpa-now (nth$ 1 (cpa-at ?rg ?tb ?xh ?xs ?gb ?os))))))

(defrule transit-goal-near-keep-speed
  "Inside goal-slow-range, but slowing would bring a contact into risk (slow-risk): keep steering
   for the goal at the ordered speed; slow down once it no longer does (or at the goal)."
  (declare (salience ?*transit*))
  (logical (ship (id ?o) (has-goal yes) (heading ?h) (ordered-heading ?oh) (ordered-speed ?os)
                 (goal-x ?gx) (goal-y ?gy) (goal-bearing ?gb)
                 (goal-range ?gr&:(< ?gr ?*goal-slow-range*)))
           (not (arrived (own ?o) (goal-x ?gx) (goal-y ?gy)))
           (slow-risk (own ?o) (other ?c) (cpa ?cpa) (tcpa ?tc) (cpa-now ?cn)))
  =>
  (assert (intent (own ?o) (level ?*transit*) (rank ?cpa) (heading (steer-or-keep ?h ?oh ?gb))
                  (rules transit-goal-slow-risk-flag transit-goal-near-keep-speed)
                  (why (format nil "transit: goal bears %s, %s yd → steer %s, keep %s kt: slowing to %s kt would bring %s to CPA %s yd in %s min (%s yd at %s kt)"
                               (fmt-deg ?gb) (fmt-yd ?gr) (fmt-deg ?gb) (fmt-kt ?os)
                               (fmt-kt ?*goal-slow-speed*) ?c (fmt-yd ?cpa) (fmt-min ?tc)
                               (fmt-yd ?cn) (fmt-kt ?os))))))

(defrule transit-goal-near-slow
  "Inside goal-slow-range: keep steering for the goal at no more than goal-slow-speed (unless
   slowing would bring a contact into risk: transit-goal-near-keep-speed)."
  (declare (salience ?*transit*))
  (logical (ship (id ?o) (has-goal yes) (heading ?h) (ordered-heading ?oh) (ordered-speed ?os)
                 (goal-x ?gx) (goal-y ?gy) (goal-bearing ?gb)
                 (goal-range ?gr&:(< ?gr ?*goal-slow-range*)))
           (not (arrived (own ?o) (goal-x ?gx) (goal-y ?gy)))
           (not (slow-risk (own ?o))))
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
