; A user rule file for the tests: replaces the built-in colreg-avoid-steer by name.
(defrule colreg-avoid-steer
  "This user steers 60 to starboard of the course held before the avoidance, at the plan's speed."
  (declare (salience ?*collision*))
  (logical (plan (own ?o) (course ?c) (offset ?off) (speed ?s) (rules $?r)))
  =>
  (assert (intent (own ?o) (level ?*collision*) (heading (norm360 (+ (- ?c ?off) 60.0))) (speed ?s)
                  (rules (add-rule ?r colreg-avoid-steer)) (why "user turn"))))
