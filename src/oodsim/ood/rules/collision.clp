;;; collision.clp -- COLREG collision avoidance: the highest priority (?*collision*).
;;;
;;; Flow: contact -> risk (logical) -> encounter (memory: situation and role) -> plan -> intent.
;;; The rules classify each encounter (Rules 13-17) and say what its role allows; the manoeuvre
;;; comes from colav-plan, a host function (ood/colav.py): a predictive evaluation of candidate
;;; course offsets and speeds against every contact and the chart, weighted by those roles (the
;;; SB-MPC family of Johansen, Perez and Cristofaro 2016).  Everything here reads own ship's facts
;;; and her contacts only: never another ship's encounter, plan or order.  When the contact is past
;;; and clear, a `resume` fact brings back the old course or the goal.  Numbers are globals from
;;; templates.clp (set from Python params).

(deffunction why-encounter "One line: situation, contact, bearing, range, CPA, TCPA -> action."
  (?sit ?c ?rb ?rg ?cpa ?tc ?intent ?crs ?spd ?bs ?aim)
  (bind ?w (format nil "%s: %s bearing %s° rel, %s yd, CPA %s yd in %s min → %s"
                   ?sit ?c (fmt-deg ?rb) (fmt-yd ?rg) (fmt-yd ?cpa) (fmt-min ?tc) ?intent))
  (if (neq ?aim "") then (bind ?w (str-cat ?w ", steer " (fmt-deg ?crs) " " ?aim)))
  (if (< ?spd (- ?bs 0.05)) then (bind ?w (str-cat ?w ", slow to " (fmt-kt ?spd) " kt")))
  ?w)

(deffunction not-acting "TRUE if the other ship has changed course by less than not-acting-turn
  and speed by less than not-acting-speed since the encounter began."
  (?h0 ?s0 ?h ?s)
  (and (< (abs (angle-diff ?h ?h0)) ?*not-acting-turn*) (< (abs (- ?s ?s0)) ?*not-acting-speed*)))

;;; ---------------------------------------------------------------- risk of collision
(defrule colreg-contact-risk-flag
  "Risk of collision: inside act-range, CPA under cpa-risk, TCPA in (0, tcpa-act): closing.  The risk stays
   while the contact does (colreg-contact-risk-clear): asserted with logical support, it was
   retracted and asserted again, waking every rule that reads it, whenever the contact's numbers moved."
  (declare (salience ?*assess*))
  (contact (own ?o) (other ?c)
           (range ?r&:(< ?r ?*act-range*))
           (cpa ?cpa&:(< ?cpa ?*cpa-risk*))
           (tcpa ?tc&:(and (> ?tc 0.0) (< ?tc ?*tcpa-act*))))
  (not (risk (own ?o) (other ?c)))
  =>
  (assert (risk (own ?o) (other ?c))))

(defrule colreg-contact-risk-clear
  "No longer a risk of collision (or the contact is gone): forget the risk, before any rule reads it."
  (declare (salience (+ ?*assess* 1)))
  ?k <- (risk (own ?o) (other ?c))
  (not (contact (own ?o) (other ?c)
                (range ?r&:(< ?r ?*act-range*))
                (cpa ?cpa&:(< ?cpa ?*cpa-risk*))
                (tcpa ?tc&:(and (> ?tc 0.0) (< ?tc ?*tcpa-act*)))))
  =>
  (retract ?k))

;;; ---------------------------------------------------------------- classify (one encounter per pair)
(deffunction both-starboard-other-gives-way "TRUE if each ship has the other on her starboard side
  (own relative bearing ?rb and target angle ?ta both under stern-sector) and the other sees own
  ship further round (?ta > ?rb): then she is the one with the other on her starboard side (Rule
  15) and own ship stands on."
  (?rb ?ta)
  (and (< ?rb ?*stern-sector*) (< ?ta ?*stern-sector*) (> ?ta ?rb)))

;;; The sector tests of the classifying rules are test CEs after the contact pattern, not slot
;;; constraints, and the pattern comes after (not (encounter ...)): so they run for contacts at risk
;;; and not yet classified only, not on every contact update.

(defrule colreg-meeting-detect
  "Head-on (Rule 14): each ship sees the other within meet-sector of her bow; both alter to starboard."
  (declare (salience ?*assess*))
  (risk (own ?o) (other ?c))
  (not (encounter (own ?o) (other ?c)))
  (contact (own ?o) (other ?c) (rel-bearing ?rb) (target-angle ?ta) (other-heading ?xh) (other-speed ?xs))
  (test (and (near-ahead ?rb ?*meet-sector*) (near-ahead ?ta ?*meet-sector*)))
  (ship (id ?o) (ordered-heading ?oh) (ordered-speed ?os))
  =>
  (assert (encounter (own ?o) (other ?c) (situation meeting) (role give-way) (action steer)
                     (base-heading ?oh) (base-speed ?os) (other-heading ?xh) (other-speed ?xs) (speed ?os)
                     (course ?oh) (since ?*now*) (acted ?*now*)
                     (intent "alter to starboard") (aim "to pass port to port")
                     (rules colreg-meeting-detect))))

(defrule colreg-overtaking-detect
  "Overtaking (Rule 13): own ship is in the other's stern sector; keep clear, alter to starboard
   and pass on her starboard side, whatever the bearing."
  (declare (salience ?*assess*))
  (risk (own ?o) (other ?c))
  (not (encounter (own ?o) (other ?c)))
  (contact (own ?o) (other ?c) (target-angle ?ta) (other-heading ?xh) (other-speed ?xs))
  (test (in-sector ?ta ?*stern-sector* (- 360.0 ?*stern-sector*)))
  (ship (id ?o) (ordered-heading ?oh) (ordered-speed ?os))
  =>
  (assert (encounter (own ?o) (other ?c) (situation overtaking) (role give-way) (action steer)
                     (base-heading ?oh) (base-speed ?os) (other-heading ?xh) (other-speed ?xs) (speed ?os)
                     (course ?oh) (since ?*now*) (acted ?*now*)
                     (intent "overtaking, keep clear") (aim "to pass on her starboard side")
                     (rules colreg-overtaking-detect))))

(defrule colreg-overtaken-detect
  "Being overtaken (Rules 13, 17): the other is in own stern sector and closing; stand on."
  (declare (salience ?*assess*))
  (risk (own ?o) (other ?c))
  (not (encounter (own ?o) (other ?c)))
  (contact (own ?o) (other ?c) (other-heading ?xh) (other-speed ?xs) (rel-bearing ?rb) (target-angle ?ta))
  (test (and (in-sector ?rb ?*stern-sector* (- 360.0 ?*stern-sector*))
             (not (in-sector ?ta ?*stern-sector* (- 360.0 ?*stern-sector*)))))
  (ship (id ?o) (ordered-heading ?oh) (ordered-speed ?os))
  =>
  (assert (encounter (own ?o) (other ?c) (situation overtaken) (role stand-on) (action hold)
                     (base-heading ?oh) (base-speed ?os) (other-heading ?xh) (other-speed ?xs) (speed ?os) (course ?oh) (since ?*now*)
                     (intent "being overtaken, stand on") (aim "")
                     (rules colreg-overtaken-detect))))

(defrule colreg-crossing-starboard-give-way
  "Crossing (Rule 15), the other on own starboard side with a course-line intercept forward of
   both beams: give way, early and substantially, to starboard and astern of her (Rules 15, 16)."
  (declare (salience ?*assess*))
  (risk (own ?o) (other ?c))
  (not (encounter (own ?o) (other ?c)))
  (contact (own ?o) (other ?c) (intercept-range ?ir&:(< ?ir ?*no-intercept*))
           (rel-bearing ?rb) (target-angle ?ta) (other-heading ?xh) (other-speed ?xs))
  (test (and (in-sector ?rb 0.0 ?*stern-sector*) (not (in-sector ?ta ?*stern-sector* (- 360.0 ?*stern-sector*)))))
  (test (not (and (near-ahead ?rb ?*meet-sector*) (near-ahead ?ta ?*meet-sector*))))
  (test (< ?rb ?*stern-sector*))
  (test (not (both-starboard-other-gives-way ?rb ?ta)))
  (ship (id ?o) (ordered-heading ?oh) (ordered-speed ?os))
  =>
  (assert (encounter (own ?o) (other ?c) (situation crossing) (role give-way) (action steer)
                     (base-heading ?oh) (base-speed ?os) (other-heading ?xh) (other-speed ?xs) (speed ?os)
                     (course ?oh) (since ?*now*) (acted ?*now*)
                     (intent "give way") (aim "to pass astern")
                     (rules colreg-crossing-starboard-give-way))))

(defrule colreg-crossing-port-stand-on
  "Crossing (Rules 15, 17), the other on own port side with an intercept forward of both beams:
   stand on (keep course and speed)."
  (declare (salience ?*assess*))
  (risk (own ?o) (other ?c))
  (not (encounter (own ?o) (other ?c)))
  (contact (own ?o) (other ?c) (other-heading ?xh) (other-speed ?xs) (intercept-range ?ir&:(< ?ir ?*no-intercept*))
           (rel-bearing ?rb) (target-angle ?ta))
  (test (and (in-sector ?rb (- 360.0 ?*stern-sector*) 360.0)
             (not (in-sector ?ta ?*stern-sector* (- 360.0 ?*stern-sector*)))))
  (test (not (and (near-ahead ?rb ?*meet-sector*) (near-ahead ?ta ?*meet-sector*))))
  (test (> ?rb (- 360.0 ?*stern-sector*)))
  (ship (id ?o) (ordered-heading ?oh) (ordered-speed ?os))
  =>
  (assert (encounter (own ?o) (other ?c) (situation crossing) (role stand-on) (action hold)
                     (base-heading ?oh) (base-speed ?os) (other-heading ?xh) (other-speed ?xs) (speed ?os) (course ?oh) (since ?*now*)
                     (intent "stand on") (aim "")
                     (rules colreg-crossing-port-stand-on))))

(defrule colreg-crossing-both-starboard-stand-on
  "Crossing (Rules 15, 17), each ship with the other on her starboard side, the other seeing own
   ship further round (both-starboard-other-gives-way; e.g. she is nearly dead ahead, own ship on
   her starboard bow): she gives way, own ship stands on."
  (declare (salience ?*assess*))
  (risk (own ?o) (other ?c))
  (not (encounter (own ?o) (other ?c)))
  (contact (own ?o) (other ?c) (other-heading ?xh) (other-speed ?xs) (intercept-range ?ir&:(< ?ir ?*no-intercept*))
           (rel-bearing ?rb) (target-angle ?ta))
  (test (not (and (near-ahead ?rb ?*meet-sector*) (near-ahead ?ta ?*meet-sector*))))
  (test (both-starboard-other-gives-way ?rb ?ta))
  (ship (id ?o) (ordered-heading ?oh) (ordered-speed ?os))
  =>
  (assert (encounter (own ?o) (other ?c) (situation crossing) (role stand-on) (action hold)
                     (base-heading ?oh) (base-speed ?os) (other-heading ?xh) (other-speed ?xs) (speed ?os) (course ?oh) (since ?*now*)
                     (intent "stand on") (aim "")
                     (rules colreg-crossing-both-starboard-stand-on))))

(defrule colreg-close-quarters-detect
  "Close quarters not classified above (e.g. no intercept forward of both beams): take the action
   that best aids avoiding collision, on either side (Rules 8, 17 b)."
  (declare (salience (- ?*assess* 10)))
  (risk (own ?o) (other ?c))
  (not (encounter (own ?o) (other ?c)))
  (contact (own ?o) (other ?c) (cpa ?cpa&:(< ?cpa ?*cpa-danger*)) (tcpa ?tc&:(< ?tc ?*tcpa-danger*))
           (other-heading ?xh) (other-speed ?xs))
  (ship (id ?o) (ordered-heading ?oh) (ordered-speed ?os))
  =>
  (assert (encounter (own ?o) (other ?c) (situation close-quarters) (role give-way) (action steer)
                     (base-heading ?oh) (base-speed ?os) (other-heading ?xh) (other-speed ?xs) (speed ?os) (course ?oh) (since ?*now*)
                     (acted ?*now*) (intent "close quarters, best action") (aim "")
                     (rules colreg-close-quarters-detect))))

;;; ---------------------------------------------------------------- the stand-on vessel acts
(defrule colreg-stand-on-act
  "Rule 17 a ii, b: the give-way vessel is not taking appropriate action -- stand-on-wait after the
   encounter began she has not changed course or speed (not-acting) -- with the CPA under cpa-risk
   within tcpa-stand-on; or close quarters (whatever she did: a wrong turn too): own ship acts
   alone.  The plan chooses how, never to port for a vessel on her port side (Rule 17 c)."
  (declare (salience ?*assess*))
  ?e <- (encounter (own ?o) (other ?c) (action hold) (state active)
                   (other-heading ?xh0) (other-speed ?xs0) (since ?since) (rules $?r))
  (contact (own ?o) (other ?c) (other-heading ?xh) (other-speed ?xs)
           (cpa ?cpa&:(< ?cpa ?*cpa-risk*)) (tcpa ?tc&:(and (>= ?tc 0.0) (< ?tc ?*tcpa-stand-on*))))
  (test (or (and (> (- ?*now* ?since) ?*stand-on-wait*) (not-acting ?xh0 ?xs0 ?xh ?xs))
            (and (< ?cpa ?*cpa-danger*) (< ?tc ?*tcpa-danger*))))
  =>
  (modify ?e (action steer) (acted ?*now*)
          (intent "stand-on vessel acts (Rule 17), give-way vessel not keeping clear")
          (rules (add-rule ?r colreg-stand-on-act))))

(defrule colreg-base-speed-inherit
  "An encounter that began while another one (or a pending resume) had already slowed her takes
   the older one's base speed: the speed before any avoidance, which the plan and the resume use."
  (declare (salience (+ ?*assess* 20)))
  ?e <- (encounter (own ?o) (state active) (since ?t) (base-speed ?b))
  (or (encounter (own ?o) (state active) (since ?t0&:(< ?t0 ?t)) (base-speed ?b0&:(> ?b0 (+ ?b 0.05))))
      (resume (own ?o) (since ?t0&:(< ?t0 ?t)) (speed ?b0&:(> ?b0 (+ ?b 0.05)))))
  =>
  (modify ?e (base-speed ?b0)))


;;; ---------------------------------------------------------------- the plan (ood/colav.py)
(deffunction colav-role "The role colav-plan weighs an encounter by: head-on and give-way (no port
  alteration; give-way also not ahead of her), overtaking, close-quarters (either side), stand-on
  (when acting, no port turn for a vessel on her port side), hold (a stand-on vessel not yet free to
  act: keep course and speed, Rule 17 a i)."
  (?sit ?role ?action)
  (if (and (eq ?role stand-on) (eq ?action hold)) then (return hold))
  (switch ?sit
    (case meeting then head-on)
    (case overtaking then overtaking)
    (case close-quarters then close-quarters)
    (default (if (eq ?role give-way) then give-way else stand-on))))

(deffunction colav-roles "Own ship ?o's active encounters as a list (other role situation ...) for colav-plan;
  a hold kept for a give-way vessel whose action has opened the CPA beyond cpa-risk (no risk of
  collision now) is left out: the plan weighs her as any contact, as before she was remembered."
  (?o)
  (bind ?out (create$))
  (do-for-all-facts ((?e encounter)) (and (eq ?e:own ?o) (eq ?e:state active))
    (bind ?kept FALSE)
    (if (eq ?e:action hold) then
      (do-for-fact ((?k contact)) (and (eq ?k:own ?o) (eq ?k:other ?e:other) (>= ?k:cpa ?*cpa-risk*))
        (bind ?kept TRUE)))
    (if (not ?kept) then
      (bind ?out (create$ ?out ?e:other (colav-role ?e:situation ?e:role ?e:action) ?e:situation))))
  ?out)

(deffunction colav-base "(heading speed rules...) own ship ?o held before her avoidance began: the
  oldest active encounter's base heading and speed, and every encounter's rules."
  (?o)
  (bind ?t 1.0e12) (bind ?h 0.0) (bind ?s 0.0) (bind ?r (create$))
  (do-for-all-facts ((?e encounter)) (and (eq ?e:own ?o) (eq ?e:state active))
    (if (< ?e:since ?t) then (bind ?t ?e:since) (bind ?h ?e:base-heading) (bind ?s ?e:base-speed))
    (progn$ (?x ?e:rules) (bind ?r (add-rule ?r ?x))))
  (create$ ?h ?s ?r))

(deffunction plan-last "(offset factor) of own ship ?o's last plan, or (0 -1) when there is none."
  (?o)
  (bind ?out (create$ 0.0 -1.0))
  (do-for-fact ((?p plan)) (eq ?p:own ?o) (bind ?out (create$ ?p:offset ?p:factor)))
  ?out)

(defrule colreg-plan
  "Encounters to act on (a give-way role, or a stand-on vessel acting alone): choose the manoeuvre
   with colav-plan -- candidate course offsets from the course held before and speeds, each
   predicted against every contact and the chart under the encounters' roles -- once every
   colav-replan seconds (colav-clock) and whenever an encounter starts to act."
  (declare (salience (- ?*assess* 20)))
  (colav-clock (tick ?k))
  (encounter (own ?o) (action steer) (state active))
  (not (plan (own ?o) (tick ?k)))
  (not (encounter (own ?o) (action steer) (state active) (alter ?f&:(<> ?f 0.0))))
  =>
  (bind ?last (plan-last ?o))
  (do-for-all-facts ((?p plan)) (eq ?p:own ?o) (retract ?p))
  (bind ?b (colav-base ?o))
  (bind ?c (colav-plan ?o (nth$ 1 ?b) (nth$ 2 ?b) (nth$ 1 ?last) (nth$ 2 ?last) (colav-roles ?o)))
  (assert (plan (own ?o) (tick ?k) (made ?*now*) (course (nth$ 1 ?c)) (speed (nth$ 2 ?c))
                (offset (nth$ 3 ?c)) (factor (nth$ 4 ?c)) (why (nth$ 5 ?c))
                (rules (add-rule (rest$ (rest$ ?b)) colreg-plan)))))

(defrule colreg-plan-again
  "An encounter started to act after the plan was made: plan again now, not at the next tick."
  (declare (salience (- ?*assess* 10)))
  ?p <- (plan (own ?o) (made ?m) (tick ?k&~-1))
  (encounter (own ?o) (action steer) (state active) (acted ?a&:(> ?a ?m)))
  =>
  (modify ?p (tick -1)))

(defrule colreg-plan-done
  "No encounter to act on any more: forget the plan."
  (declare (salience (- ?*assess* 10)))
  ?p <- (plan (own ?o))
  (not (encounter (own ?o) (action steer) (state active)))
  =>
  (retract ?p))

(defrule colreg-avoid-steer
  "Steer the plan's course and speed."
  (declare (salience ?*collision*))
  (logical (plan (own ?o) (course ?c) (speed ?s) (why ?w) (rules $?r)))
  =>
  (assert (intent (own ?o) (level ?*collision*) (heading ?c) (speed ?s)
                  (rules (add-rule ?r colreg-avoid-steer)) (why ?w))))

(defrule colreg-fixed-steer
  "An encounter whose classifier fixed its own alteration (alter not 0: a user rule's, say) is
   steered as given -- its course and speed -- and colav-plan leaves that ship's encounters alone."
  (declare (salience ?*collision*))
  (logical (encounter (own ?o) (action steer) (state active) (alter ?f&:(<> ?f 0.0)) (course ?c)
                      (speed ?s) (situation ?sit) (other ?x) (role ?ro) (intent ?i) (rules $?r)))
  =>
  (assert (intent (own ?o) (level ?*collision*) (heading ?c) (speed ?s)
                  (rules (add-rule ?r colreg-fixed-steer))
                  (why (str-cat ?sit ": " ?x " (" ?ro ") → " ?i ": steer " (fmt-deg ?c) " at " (fmt-kt ?s)
                             " kt, the classifier's fixed alteration of " ?f "°")))))

;;; ---------------------------------------------------------------- end of an encounter
(deffunction resume-clears "TRUE if own ship steering ?h at ?s kt (the course she would resume)
  would pass the contact at least clear-range off, or is opening from her (TCPA < 0)."
  (?rg ?tb ?xh ?xs ?h ?s)
  (bind ?r (cpa-at ?rg ?tb ?xh ?xs ?h ?s))
  (or (>= (nth$ 1 ?r) ?*clear-range*) (< (nth$ 2 ?r) 0.0)))

(defrule colreg-encounter-past-clear
  "Past CPA or no longer closing (TCPA <= 0), and the course she would resume (the goal bearing,
   else the base course, at the base speed) passes the other at least clear-range off or opens
   from her: the encounter is over.  Until then a ship that has manoeuvred keeps clear (Rules 8 d,
   16: keep well clear until finally past and clear) instead of turning back into the situation.
   A stand-on vessel still holding is clear as soon as the CPA is past: keeping clear of her course
   and speed is the other's duty (Rule 17 d)."
  (declare (salience (+ ?*assess* 10)))
  ?e <- (encounter (own ?o) (other ?c) (state active) (action ?act) (base-heading ?bh) (base-speed ?bs))
  (contact (own ?o) (other ?c) (tcpa ?tc&:(<= ?tc 0.0)) (range ?r)
           (true-bearing ?tb) (other-heading ?xh) (other-speed ?xs))
  (ship (id ?o) (has-goal ?g) (goal-bearing ?gb))
  (test (or (eq ?act hold)
            (resume-clears ?r ?tb ?xh ?xs (if (eq ?g yes) then ?gb else ?bh) ?bs)))
  =>
  (modify ?e (state clear)))

(defrule colreg-encounter-resume-clear
  "Still short of the CPA, but the other holds the course she had when it began (within
   not-acting-turn: she is not manoeuvring, so the prediction stands) and neither own ship's present
   course (no risk flag) nor the one she would resume (clear-range off, or opening) leaves a risk of
   collision: the encounter she manoeuvred for is over -- a ship that ends up running beside the
   other does not keep her avoiding course for ever."
  (declare (salience (+ ?*assess* 10)))
  ?e <- (encounter (own ?o) (other ?c) (state active) (action steer) (base-heading ?bh) (base-speed ?bs)
                   (other-heading ?xh0))
  (not (risk (own ?o) (other ?c)))
  (contact (own ?o) (other ?c) (tcpa ?tc&:(> ?tc 0.0)) (range ?r)
           (true-bearing ?tb) (other-heading ?xh&:(< (abs (angle-diff ?xh ?xh0)) ?*not-acting-turn*))
           (other-speed ?xs))
  (ship (id ?o) (has-goal ?g) (goal-bearing ?gb))
  (test (resume-clears ?r ?tb ?xh ?xs (if (eq ?g yes) then ?gb else ?bh) ?bs))
  =>
  (modify ?e (state clear)))

(defrule colreg-encounter-far-clear
  "The contact has opened beyond act-range: the encounter is over."
  (declare (salience (+ ?*assess* 10)))
  ?e <- (encounter (own ?o) (other ?c) (state active))
  (contact (own ?o) (other ?c) (range ?r&:(> ?r ?*act-range*)))
  =>
  (modify ?e (state clear)))

(defrule colreg-encounter-lost-clear
  "The contact is no longer sensed: the encounter is over."
  (declare (salience (+ ?*assess* 10)))
  ?e <- (encounter (own ?o) (other ?c) (state active))
  (not (contact (own ?o) (other ?c)))
  =>
  (modify ?e (state clear)))

(defrule colreg-stand-on-released-clear
  "Standing on, and the two no longer close (TCPA < 0: past the CPA), or the CPA has opened beyond
   cpa-risk while the other holds the course and speed she had when it began (not-acting: own
   ship's or her own drift opened it): nothing to hold any more.  A give-way vessel whose action
   opened it is kept: should her CPA dip under cpa-risk again, she is judged (Rule 17 a ii) against
   the course she had before she acted, not against the course her action left her on."
  (declare (salience (+ ?*assess* 10)))
  ?e <- (encounter (own ?o) (other ?c) (action hold) (state active) (other-heading ?xh0) (other-speed ?xs0))
  (contact (own ?o) (other ?c) (cpa ?cpa) (tcpa ?tc) (other-heading ?xh) (other-speed ?xs))
  (test (or (< ?tc 0.0) (and (>= ?cpa ?*cpa-risk*) (not-acting ?xh0 ?xs0 ?xh ?xs))))
  =>
  (modify ?e (state clear)))

(defrule colreg-clear-hold-forget
  "A stand-on encounter never changed course: forget it."
  (declare (salience (+ ?*assess* 5)))
  ?e <- (encounter (action hold) (state clear))
  =>
  (retract ?e))

(defrule colreg-clear-remember-resume
  "An avoiding encounter is over: remember the course and speed held before it."
  (declare (salience (+ ?*assess* 5)))
  ?e <- (encounter (own ?o) (other ?c) (action steer) (state clear) (base-heading ?bh)
                   (base-speed ?bs) (since ?t))
  (not (resume (own ?o)))
  =>
  (retract ?e)
  (assert (resume (own ?o) (heading ?bh) (speed ?bs) (other ?c) (since ?t))))

(defrule colreg-clear-keep-older-resume
  "Another encounter began earlier and its resume is kept: forget this one."
  (declare (salience (+ ?*assess* 5)))
  ?e <- (encounter (own ?o) (action steer) (state clear) (since ?t))
  (resume (own ?o) (since ?t0&:(<= ?t0 ?t)))
  =>
  (retract ?e))

(defrule colreg-clear-replace-newer-resume
  "This encounter began before the one whose resume is pending: resume its base instead."
  (declare (salience (+ ?*assess* 5)))
  ?e <- (encounter (own ?o) (other ?c) (action steer) (state clear) (base-heading ?bh)
                   (base-speed ?bs) (since ?t))
  ?r <- (resume (own ?o) (since ?t0&:(> ?t0 ?t)))
  =>
  (retract ?e)
  (modify ?r (heading ?bh) (speed ?bs) (other ?c) (since ?t)))

(defrule colreg-stand-on-hold
  "Rule 17 a i: the stand-on vessel keeps her course and speed (outranks zone and transit turns,
   not grounding avoidance)."
  (declare (salience ?*hold*))
  (logical (encounter (own ?o) (other ?c) (action hold) (state active) (situation ?sit)
                      (intent ?in) (rules $?r))
           (contact (own ?o) (other ?c) (range ?rg) (rel-bearing ?rb) (cpa ?cpa) (tcpa ?tc))
           (ship (id ?o) (ordered-heading ?oh) (ordered-speed ?os)))
  =>
  (assert (intent (own ?o) (level ?*hold*) (rank ?cpa) (heading ?oh) (speed ?os)
                  (rules (add-rule ?r colreg-stand-on-hold))
                  (why-fn why-encounter) (why-args ?sit ?c ?rb ?rg ?cpa ?tc ?in ?oh ?os ?os ""))))

(defrule colreg-resume-goal
  "Clear of every avoiding encounter: head for the goal again at the speed held before."
  (declare (salience ?*resume*))
  (logical (resume (own ?o) (speed ?s) (other ?c))
           (ship (id ?o) (has-goal yes) (heading ?h) (ordered-heading ?oh) (goal-bearing ?gb))
           (not (encounter (own ?o) (action steer) (state active))))
  =>
  (assert (intent (own ?o) (level ?*resume*) (heading (steer-or-keep ?h ?oh ?gb)) (speed ?s)
                  (rules colreg-encounter-past-clear colreg-resume-goal)
                  (why (format nil "clear of %s: resume goal, steer %s at %s kt"
                               ?c (fmt-deg ?gb) (fmt-kt ?s))))))

(defrule colreg-resume-course
  "Clear of every avoiding encounter, no goal: back to the course and speed held before."
  (declare (salience ?*resume*))
  (logical (resume (own ?o) (heading ?bh) (speed ?s) (other ?c) (course ?cs))
           (ship (id ?o) (has-goal no))
           (not (encounter (own ?o) (action steer) (state active))))
  =>
  (assert (intent (own ?o) (level ?*resume*) (heading (if (eq ?cs yes) then ?bh else -1.0)) (speed ?s)
                  (rules colreg-encounter-past-clear colreg-resume-course)
                  (why (format nil "clear of %s: resume course %s at %s kt"
                               ?c (fmt-deg ?bh) (fmt-kt ?s))))))

(defrule colreg-resume-done-forget
  "The resumed speed (and, without a goal, course) is ordered: the resume is done."
  (declare (salience ?*assess*))
  ?r <- (resume (own ?o) (heading ?bh) (speed ?s) (course ?cs))
  (ship (id ?o) (has-goal ?g) (ordered-heading ?oh) (ordered-speed ?os&:(< (abs (- ?os ?s)) 0.05)))
  (test (or (eq ?g yes) (eq ?cs no) (< (abs (angle-diff ?bh ?oh)) 0.5)))
  =>
  (retract ?r))

(defrule colreg-resume-shore-forget
  "A shore turn supersedes a pending resume of course (no goal): resume only the speed."
  (declare (salience ?*assess*))
  ?r <- (resume (own ?o) (course yes))
  (ship (id ?o) (has-goal no))
  (shore-near (own ?o))
  =>
  (modify ?r (course no)))

;;; ---------------------------------------------------------------- shore turns and contacts
;;; Beyond the seed (Rule 8 a, good seamanship): a shore or zone turn is chosen from the chart
;;; alone, and outranks the stand-on vessel's hold and a contact not yet classified.  A turn chosen
;;; from the chart alone can cross a contact's bow: these helpers let shoreline.clp keep its turns
;;; clear of contacts (docs/incidents.md, 'Shore and zone rules': a zone turn across a contact's bow).
(deffunction contacts-cpa-min "The nearest approach (yd) of own ship ?o's contacts if she steered
  ?h at ?s kt, and that contact: (create$ yd other), over the contacts nearer than ?within yd.
  For a contact closing within ?horizon s (0 <= TCPA < ?horizon) its CPA, else its present range;
  (create$ 1e9 nil) without contacts."
  (?o ?h ?s ?horizon ?within)
  (bind ?m 1.0e9)
  (bind ?who nil)
  (do-for-all-facts ((?c contact)) (and (eq ?c:own ?o) (< ?c:range ?within))
    (bind ?r (cpa-at ?c:range ?c:true-bearing ?c:other-heading ?c:other-speed ?h ?s))
    (bind ?v (if (and (>= (nth$ 2 ?r) 0.0) (< (nth$ 2 ?r) ?horizon)) then (nth$ 1 ?r) else ?c:range))
    (if (< ?v ?m) then (bind ?m ?v) (bind ?who ?c:other)))
  (create$ ?m ?who))

(deffunction turn-into-contact "TRUE if own ship ?o steering ?to at ?s kt instead of ?from would
  bring a contact nearer than 2 x cpa-risk and closing within tcpa-act inside cpa-danger, and
  nearer than on ?from (by more than 5 yd).  Not for contacts farther off: setting a turn aside for
  a distant contact changes the tracks for no present danger (docs/incidents.md, 'Shore and zone
  rules': a zone turn set aside for a far contact)."
  (?o ?from ?to ?s)
  (bind ?c (nth$ 1 (contacts-cpa-min ?o ?to ?s ?*tcpa-act* (* 2.0 ?*cpa-risk*))))
  (and (< ?c ?*cpa-danger*) (< ?c (- (nth$ 1 (contacts-cpa-min ?o ?from ?s ?*tcpa-act* (* 2.0 ?*cpa-risk*))) 5.0))))

(deffunction shore-side-clear-of-contacts "Signed shore turn for ?o heading ?h at ?s kt: ?tu, or the
  open-side turn to the other side (open-turn-on) when ?tu would bring a contact closing within
  tcpa-stand-on inside cpa-danger (a CPA further off leaves COLREG time to act, and a turn moved
  toward the shore for it can ground her), the other side's turning circle fits (turn-fits), its
  ray is clear beyond ?need (open water) and its turn passes every contact farther off (by
  cpa-danger / 4) (docs/incidents.md, 'Shore and zone rules': a shore turn moved for a far contact)."
  (?o ?h ?s ?tu ?p90 ?p60 ?p30 ?s30 ?s60 ?s90 ?need ?td)
  (bind ?c (nth$ 1 (contacts-cpa-min ?o (norm360 (+ ?h ?tu)) ?s ?*tcpa-stand-on* ?*act-range*)))
  (if (>= ?c ?*cpa-danger*) then (return ?tu))
  (bind ?side (- 0 (sign ?tu)))
  (if (not (turn-fits ?side ?p90 ?p60 ?p30 ?s30 ?s60 ?s90 ?td)) then (return ?tu))
  (bind ?tu2 (open-turn-on ?side ?p90 ?p60 ?p30 ?s30 ?s60 ?s90 ?need))
  (if (< (ray-toward ?tu2 ?p90 ?p60 ?p30 ?s30 ?s60 ?s90) ?need) then (return ?tu))
  (if (> (nth$ 1 (contacts-cpa-min ?o (norm360 (+ ?h ?tu2)) ?s ?*tcpa-stand-on* ?*act-range*)) (+ ?c (* 0.25 ?*cpa-danger*)))
   then ?tu2 else ?tu))

(deffunction why-shore-contact "'; to port/starboard, not to starboard/port: that turn brings C within N yd'
  when the shore turn ?tu was moved to the other side from ?tu0 for contact reasons, else ''."
  (?o ?h ?s ?tu0 ?tu)
  (if (= (sign ?tu0) (sign ?tu)) then (return ""))
  (bind ?r (contacts-cpa-min ?o (norm360 (+ ?h ?tu0)) ?s ?*tcpa-stand-on* ?*act-range*))
  (format nil "; not to %s: that turn brings %s within %s yd"
          (if (> ?tu0 0.0) then "starboard" else "port") (nth$ 2 ?r) (fmt-yd (nth$ 1 ?r))))
