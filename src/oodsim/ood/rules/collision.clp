;;; collision.clp -- COLREG collision avoidance: the highest priority (?*collision*).
;;;
;;; Flow: contact -> risk (logical) -> encounter (memory: situation, role, base course, avoiding
;;; course) -> intent (logical).  Encounters are modified when the give-way turn is not enough
;;; (Rule 8), when the stand-on vessel must act alone (Rule 17), at close quarters (slow down),
;;; and end when the contact is past and clear; then a `resume` fact brings back the old course
;;; or the goal.  Numbers are globals from templates.clp (set from Python params).

(deffunction why-encounter "One line: situation, contact, bearing, range, CPA, TCPA -> action."
  (?sit ?c ?rb ?rg ?cpa ?tc ?intent ?crs ?spd ?bs ?aim)
  (bind ?w (format nil "%s: %s bearing %s° rel, %s yd, CPA %s yd in %s min → %s"
                   ?sit ?c (fmt-deg ?rb) (fmt-yd ?rg) (fmt-yd ?cpa) (fmt-min ?tc) ?intent))
  (if (neq ?aim "") then (bind ?w (str-cat ?w ", steer " (fmt-deg ?crs) " " ?aim)))
  (if (< ?spd (- ?bs 0.05)) then (bind ?w (str-cat ?w ", slow to " (fmt-kt ?spd) " kt")))
  ?w)

(deffunction threat-rank "Rank of an avoiding intent: CPA (yd), ties broken by TCPA (s)."
  (?cpa ?tcpa)
  (+ ?cpa (* 0.001 ?tcpa)))

(deffunction not-acting "TRUE if the other ship has changed course by less than not-acting-turn
  and speed by less than not-acting-speed since the encounter began."
  (?h0 ?s0 ?h ?s)
  (and (< (abs (angle-diff ?h ?h0)) ?*not-acting-turn*) (< (abs (- ?s ?s0)) ?*not-acting-speed*)))

(deffunction slow-helps "TRUE if slowing to slow-factor of ?bs kt on heading ?h does not bring the
  contact closer than holding ?bs (Rule 8 e: slacken speed to avoid collision or to gain time).
  Slowing brings her closer when the other would pass astern of her: it holds her back on the other's track (a
  stand-on vessel slowing for a give-way vessel that steers to pass astern of her; and two ships
  that both slow keep the CPA they had -- lake seeds 139 and 060: both slowed, collision)."
  (?rg ?tb ?xh ?xs ?h ?bs)
  (>= (nth$ 1 (cpa-at ?rg ?tb ?xh ?xs ?h (* ?bs ?*slow-factor*)))
      (- (nth$ 1 (cpa-at ?rg ?tb ?xh ?xs ?h ?bs)) 5.0)))

(deffunction turn-side "Side to turn ?turn degrees from heading ?h at ?s kt, away from a contact
  at relative bearing ?rb: starboard for one on the port side (Rule 17 c: never to port for her);
  for one on the starboard side the side whose turn passes her farther off (cpa-at), starboard on
  a tie."
  (?rb ?rg ?tb ?xh ?xs ?h ?s ?turn)
  (if (>= ?rb 180.0) then (return starboard))
  (bind ?cs (nth$ 1 (cpa-at ?rg ?tb ?xh ?xs (norm360 (+ ?h ?turn)) ?s)))
  (bind ?cp (nth$ 1 (cpa-at ?rg ?tb ?xh ?xs (norm360 (- ?h ?turn)) ?s)))
  (if (> ?cp ?cs) then port else starboard))

(deffunction passes-starboard-to-starboard "TRUE if, on the present courses (own ?h at ?s kt, the other
  ?xh at ?xs kt, at range ?rg and true bearing ?tb), the other passes down own starboard side at a
  CPA of at least 100 yd on a course more than 90 degrees from own: then she sees own ship pass down
  her starboard side too."
  (?rg ?tb ?xh ?xs ?h ?s)
  (if (<= (abs (angle-diff ?h ?xh)) 90.0) then (return FALSE))
  (bind ?r (cpa-at ?rg ?tb ?xh ?xs ?h ?s))
  (if (or (< (nth$ 1 ?r) 100.0) (< (nth$ 2 ?r) 0.0)) then (return FALSE))
  (bind ?t (nth$ 2 ?r))
  (bind ?cx (+ (* ?rg (sin (deg-rad ?tb))) (* ?t ?*kt-yds* (- (* ?xs (sin (deg-rad ?xh))) (* ?s (sin (deg-rad ?h)))))))
  (bind ?cy (+ (* ?rg (cos (deg-rad ?tb))) (* ?t ?*kt-yds* (- (* ?xs (cos (deg-rad ?xh))) (* ?s (cos (deg-rad ?h)))))))
  (bind ?rel (angle-diff ?h (rad-deg (atan2 ?cx ?cy))))
  (> ?rel 0.0))

(deffunction close-quarters-side "Side of the close-quarters turn: port when the two pass starboard
  to starboard on opposing courses (passes-starboard-to-starboard: both ships see it, both turn away
  to port and the pass opens); else turn-side.  By turn-side alone each ship picked the side her own
  turn passed farther off, assuming the other held on: the carrier turned to starboard to cross
  ahead of the oiler while the oiler turned to port, and the two turns converged onto parallel
  courses 170 yd apart (lake seed 6, collision)."
  (?rb ?rg ?tb ?xh ?xs ?h ?s ?turn)
  (if (and (< ?rb 180.0) (passes-starboard-to-starboard ?rg ?tb ?xh ?xs ?h ?s)) then port
   else (turn-side ?rb ?rg ?tb ?xh ?xs ?h ?s ?turn)))

;;; ---------------------------------------------------------------- risk of collision
(defrule colreg-contact-risk-flag
  "Risk of collision: inside act-range, CPA under cpa-risk, TCPA in [0, tcpa-act).  The risk stays
   while the contact does (colreg-contact-risk-clear): asserted with logical support, it was
   retracted and asserted again, waking every rule that reads it, whenever the contact's numbers moved."
  (declare (salience ?*assess*))
  (contact (own ?o) (other ?c)
           (range ?r&:(< ?r ?*act-range*))
           (cpa ?cpa&:(< ?cpa ?*cpa-risk*))
           (tcpa ?tc&:(and (>= ?tc 0.0) (< ?tc ?*tcpa-act*))))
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
                (tcpa ?tc&:(and (>= ?tc 0.0) (< ?tc ?*tcpa-act*)))))
  =>
  (retract ?k))

;;; ---------------------------------------------------------------- classify (one encounter per pair)
(deffunction both-starboard-other-gives-way "TRUE if each ship has the other on her starboard side
  (own relative bearing ?rb and target angle ?ta both under stern-sector) and the other sees own
  ship further round (?ta > ?rb): then she is the one with the other on her starboard side (Rule
  15) and own ship stands on.  Without it both gave way and both turned to starboard (lake seed 15:
  the carrier dead ahead of the cruiser, the cruiser 072 on the carrier's bow, 138 yd)."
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
  (contact (own ?o) (other ?c) (rel-bearing ?rb) (target-angle ?ta))
  (test (and (near-ahead ?rb ?*meet-sector*) (near-ahead ?ta ?*meet-sector*)))
  (ship (id ?o) (ordered-heading ?oh) (ordered-speed ?os))
  =>
  (assert (encounter (own ?o) (other ?c) (situation meeting) (role give-way) (action steer)
                     (base-heading ?oh) (base-speed ?os) (speed ?os)
                     (course (norm360 (+ ?oh ?*alter*))) (alter ?*alter*) (since ?*now*)
                     (intent "alter to starboard") (aim "to pass port to port")
                     (rules colreg-meeting-detect))))

(defrule colreg-overtaking-detect
  "Overtaking (Rule 13): own ship is in the other's stern sector; keep clear, alter to starboard
   and pass on her starboard side, whatever the bearing."
  (declare (salience ?*assess*))
  (risk (own ?o) (other ?c))
  (not (encounter (own ?o) (other ?c)))
  (contact (own ?o) (other ?c) (target-angle ?ta))
  (test (in-sector ?ta ?*stern-sector* (- 360.0 ?*stern-sector*)))
  (ship (id ?o) (ordered-heading ?oh) (ordered-speed ?os))
  =>
  (assert (encounter (own ?o) (other ?c) (situation overtaking) (role give-way) (action steer)
                     (base-heading ?oh) (base-speed ?os) (speed ?os)
                     (course (norm360 (+ ?oh ?*alter*))) (alter ?*alter*) (since ?*now*)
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
   both beams: give way, steer her true bearing + alter to pass astern (at least alter to starboard)."
  (declare (salience ?*assess*))
  (risk (own ?o) (other ?c))
  (not (encounter (own ?o) (other ?c)))
  (contact (own ?o) (other ?c) (true-bearing ?tb) (intercept-range ?ir&:(< ?ir ?*no-intercept*))
           (rel-bearing ?rb) (target-angle ?ta))
  (test (and (in-sector ?rb 0.0 ?*stern-sector*) (not (in-sector ?ta ?*stern-sector* (- 360.0 ?*stern-sector*)))))
  (test (not (and (near-ahead ?rb ?*meet-sector*) (near-ahead ?ta ?*meet-sector*))))
  (test (< ?rb ?*stern-sector*))
  (test (not (both-starboard-other-gives-way ?rb ?ta)))
  (ship (id ?o) (ordered-heading ?oh) (ordered-speed ?os))
  =>
  (bind ?crs (starboard-course ?oh (+ ?tb ?*alter*)))
  (assert (encounter (own ?o) (other ?c) (situation crossing) (role give-way) (action steer)
                     (base-heading ?oh) (base-speed ?os) (speed ?os)
                     (course ?crs) (alter (norm360 (- ?crs ?oh))) (since ?*now*)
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
  "Close quarters not classified above (e.g. no intercept forward of both beams): alter alter
   degrees and slow down (Rules 8, 17 b) -- to starboard, or for a vessel on her starboard side to
   the side that passes her farther off (turn-side).  Two ships each with the other on her
   starboard bow, passing starboard to starboard, both turned to starboard, toward each other
   (lake seed 68: CPA 791 -> 55 yd, collision); now both turn away to port."
  (declare (salience (- ?*assess* 10)))
  (risk (own ?o) (other ?c))
  (not (encounter (own ?o) (other ?c)))
  (contact (own ?o) (other ?c) (cpa ?cpa&:(< ?cpa ?*cpa-danger*)) (tcpa ?tc&:(< ?tc ?*tcpa-danger*))
           (range ?rg) (true-bearing ?tb) (other-heading ?xh) (other-speed ?xs) (rel-bearing ?rb))
  (ship (id ?o) (ordered-heading ?oh) (ordered-speed ?os))
  =>
  (bind ?a (if (eq (close-quarters-side ?rb ?rg ?tb ?xh ?xs ?oh ?os ?*alter*) port) then (- 0.0 ?*alter*) else ?*alter*))
  (bind ?crs (norm360 (+ ?oh ?a)))
  (assert (encounter (own ?o) (other ?c) (situation close-quarters) (role give-way) (action steer)
                     (base-heading ?oh) (base-speed ?os)
                     (speed (if (slow-helps ?rg ?tb ?xh ?xs ?crs ?os) then (* ?os ?*slow-factor*) else ?os))
                     (course ?crs) (alter ?a) (since ?*now*)
                     (intent (if (< ?a 0.0) then "close quarters, alter to port (she is on the starboard bow)"
                                 else "close quarters, alter to starboard")) (aim "")
                     (rules colreg-close-quarters-detect))))

;;; ---------------------------------------------------------------- adjust the encounter
(deffunction stand-on-side "Side the stand-on vessel acting alone turns to (turn-side with
  stand-on-alter): starboard for a vessel on her port side (Rule 17 c), for one on her starboard
  side (abaft the beam when being overtaken, or one that has crossed to her starboard bow) the
  side whose turn passes her farther off."
  (?rb ?rg ?tb ?xh ?xs ?h ?s)
  (turn-side ?rb ?rg ?tb ?xh ?xs ?h ?s ?*stand-on-alter*))

(defrule colreg-stand-on-act-starboard
  "Rule 17 a ii, b, c: the give-way vessel is not keeping clear (stand-on-wait after the encounter
   began she has not changed course or speed, CPA still under cpa-risk, TCPA under tcpa-stand-on;
   or close quarters): act alone, to starboard -- never to port for a vessel on own port side.
   The turn is from the heading she is on (ordered), not the one she had when the encounter began:
   a shore turn in between made that one stale (lake seed 131: a 130-degree turn at 437 yd)."
  (declare (salience ?*assess*))
  ?e <- (encounter (own ?o) (other ?c) (action hold) (state active)
                   (other-heading ?xh0) (other-speed ?xs0) (since ?since) (rules $?r))
  (contact (own ?o) (other ?c) (rel-bearing ?rb) (other-heading ?xh) (other-speed ?xs)
           (range ?rg) (true-bearing ?tb)
           (cpa ?cpa&:(< ?cpa ?*cpa-risk*)) (tcpa ?tc&:(and (>= ?tc 0.0) (< ?tc ?*tcpa-stand-on*))))
  (ship (id ?o) (ordered-heading ?oh) (ordered-speed ?os))
  (test (or (and (> (- ?*now* ?since) ?*stand-on-wait*) (not-acting ?xh0 ?xs0 ?xh ?xs))
            (and (< ?cpa ?*cpa-danger*) (< ?tc ?*tcpa-danger*))))
  (test (eq (stand-on-side ?rb ?rg ?tb ?xh ?xs ?oh ?os) starboard))
  =>
  (modify ?e (action steer) (base-heading ?oh) (course (norm360 (+ ?oh ?*stand-on-alter*)))
          (alter ?*stand-on-alter*)
          (intent "stand-on vessel acts (Rule 17), give-way vessel not keeping clear")
          (aim "to starboard") (rules (add-rule ?r colreg-stand-on-act-starboard))))

(defrule colreg-stand-on-act-port
  "Rule 17 a ii: as above for a vessel on own starboard side whom a turn to port passes farther off
   (being overtaken from the starboard quarter, or she has crossed ahead to the starboard bow): turn
   away from her, to port.  Only by the CPA of the two turns: the bearing alone turned the cruiser
   to port across the bow of a carrier 2 degrees on her starboard bow on a near-reciprocal course
   (lake seed 118, collision)."
  (declare (salience ?*assess*))
  ?e <- (encounter (own ?o) (other ?c) (action hold) (state active)
                   (other-heading ?xh0) (other-speed ?xs0) (since ?since) (rules $?r))
  (contact (own ?o) (other ?c) (rel-bearing ?rb) (other-heading ?xh) (other-speed ?xs)
           (range ?rg) (true-bearing ?tb)
           (cpa ?cpa&:(< ?cpa ?*cpa-risk*)) (tcpa ?tc&:(and (>= ?tc 0.0) (< ?tc ?*tcpa-stand-on*))))
  (ship (id ?o) (ordered-heading ?oh) (ordered-speed ?os))
  (test (or (and (> (- ?*now* ?since) ?*stand-on-wait*) (not-acting ?xh0 ?xs0 ?xh ?xs))
            (and (< ?cpa ?*cpa-danger*) (< ?tc ?*tcpa-danger*))))
  (test (eq (stand-on-side ?rb ?rg ?tb ?xh ?xs ?oh ?os) port))
  =>
  (modify ?e (action steer) (base-heading ?oh) (course (norm360 (- ?oh ?*stand-on-alter*)))
          (alter (- 0.0 ?*stand-on-alter*))
          (intent "stand-on vessel acts (Rule 17), give-way vessel not keeping clear")
          (aim "away to port") (rules (add-rule ?r colreg-stand-on-act-port))))

(deffunction alter-limit "Largest alteration (deg from the base course) of colreg-give-way-alter-more
  for a contact at CPA ?cpa yd in ?tc s: alter-max, or 180 with the CPA under cpa-danger within
  tcpa-stand-on (when the stand-on vessel may act alone: Rule 17 a ii): then any further turn that
  opens the CPA is taken (Rule 8 a, e) --
  the oiler, 120 degrees round from her base course to pass astern of a cruiser that had since
  stopped (her turn blocked by the shore), held that course straight at her at 6 kt for five
  minutes (lake seed 130, collision at 41 yd; scenario lake-giveway-stopped-cruiser)."
  (?cpa ?tc)
  (if (and (< ?cpa ?*cpa-danger*) (>= ?tc 0.0) (< ?tc ?*tcpa-stand-on*)) then 180.0 else ?*alter-max*))

(defrule colreg-give-way-alter-more
  "Rule 8: the turn is done but CPA is still under cpa-risk and closing: alter alter-step more
   to starboard (up to alter-limit from the base course: alter-max, 180 when the CPA is under
   cpa-danger within tcpa-stand-on) -- while
   the other is forward of the beam.
   Once she is abaft the beam a further turn away only brings her astern onto a parallel course
   (a stand-on vessel acting alone ran ahead of a vessel from her port quarter at the same or a
   higher speed: the encounter dragged on for an hour, or she was overtaken close aboard).
   Only when the further turn opens the CPA: turning on toward the other's course only brings the
   two onto parallel courses (imazu-13, stand-on acting alone: four steps, each closer, then an
   hour beside TS3)."
  (declare (salience ?*assess*))
  ?e <- (encounter (own ?o) (other ?c) (action steer) (state active) (course ?crs) (speed ?s)
                   (alter ?a&:(>= ?a 0.0)) (rules $?r))
  (ship (id ?o) (heading ?h&:(< (abs (angle-diff ?crs ?h)) ?*turn-settle*)))
  (contact (own ?o) (other ?c) (cpa ?cpa&:(< ?cpa ?*cpa-risk*)) (tcpa ?tc&:(>= ?tc 0.0))
           (rel-bearing ?rb&:(or (<= ?rb 90.0) (>= ?rb 270.0)))
           (range ?rg) (true-bearing ?tb) (other-heading ?xh) (other-speed ?xs))
  (test (< ?a (alter-limit ?cpa ?tc)))
  (test (> (nth$ 1 (cpa-at ?rg ?tb ?xh ?xs (norm360 (+ ?crs (min ?*alter-step* (- (alter-limit ?cpa ?tc) ?a)))) ?s))
           (+ (nth$ 1 (cpa-at ?rg ?tb ?xh ?xs ?crs ?s)) 5.0)))
  =>
  (bind ?step (min ?*alter-step* (- (alter-limit ?cpa ?tc) ?a)))
  (modify ?e (course (norm360 (+ ?crs ?step))) (alter (+ ?a ?step))
          (rules (add-rule ?r colreg-give-way-alter-more))))

(defrule colreg-give-way-course-stale
  "The avoiding course was chosen when the encounter began; she is not on it (a shoal kept her on
   her heading, or a shore turn had the helm) and the other has since altered: steering it now would
   pass her closer (cpa-at, by more than cpa-danger / 8) than the heading she is on.  Keep that
   heading instead (alter from it again only where a further turn opens the CPA,
   colreg-give-way-alter-more).  The cruiser, kept on 301 by the shoal while the oiler she gave way
   to turned 74 degrees and came down on her from ahead (to pass astern of her at 964 yd), turned to
   the stale course 015 the moment the shoal cleared -- across the oiler's bow (lake seed 107,
   collision at 9 yd; scenario lake-giveway-stale-course).  Only once the encounter is older than
   stand-on-wait: when it begins, the turn is simply not ordered yet."
  (declare (salience ?*assess*))
  ?e <- (encounter (own ?o) (other ?c) (role give-way) (action steer) (state active)
                   (since ?since) (base-heading ?bh) (course ?crs) (speed ?s) (rules $?r))
  (ship (id ?o) (ordered-heading ?oh&:(> (abs (angle-diff ?crs ?oh)) ?*turn-settle*)))
  (contact (own ?o) (other ?c) (tcpa ?tc&:(>= ?tc 0.0))
           (range ?rg) (true-bearing ?tb) (other-heading ?xh) (other-speed ?xs))
  (test (> (- ?*now* ?since) ?*stand-on-wait*))
  (test (< (nth$ 1 (cpa-at ?rg ?tb ?xh ?xs ?crs ?s))
           (- (nth$ 1 (cpa-at ?rg ?tb ?xh ?xs ?oh ?s)) (* 0.125 ?*cpa-danger*))))
  =>
  (modify ?e (course ?oh) (alter (max 0.0 (angle-diff ?oh ?bh)))
          (aim "(on her heading: the turn would now pass her closer)")
          (rules (add-rule ?r colreg-give-way-course-stale))))

(defrule colreg-close-quarters-slow
  "Close quarters (CPA under cpa-danger, TCPA under tcpa-danger): turning alone cannot clear in
   time, reduce to slow-factor of the base speed as well -- if that does not bring her closer
   (slow-helps, on the avoiding course); not when being overtaken (see colreg-course-blocked-slow)."
  (declare (salience ?*assess*))
  ?e <- (encounter (own ?o) (other ?c) (action steer) (state active) (base-speed ?bs) (course ?crs)
                   (speed ?s&:(> ?s (* ?bs ?*slow-factor*))) (situation ~overtaken) (rules $?r))
  (contact (own ?o) (other ?c) (cpa ?cpa&:(< ?cpa ?*cpa-danger*))
           (tcpa ?tc&:(and (>= ?tc 0.0) (< ?tc ?*tcpa-danger*)))
           (range ?rg) (true-bearing ?tb) (other-heading ?xh) (other-speed ?xs))
  (test (slow-helps ?rg ?tb ?xh ?xs ?crs ?bs))
  =>
  (modify ?e (speed (* ?bs ?*slow-factor*)) (rules (add-rule ?r colreg-close-quarters-slow))))

(deffunction stopped-cpa "Nearest approach (yd) of the contact if own ship took all way off: the
  other's own track past a fixed point (her present range when she is opening)."
  (?rg ?tb ?xh ?xs)
  (bind ?r (cpa-at ?rg ?tb ?xh ?xs 0.0 0.0))
  (if (< (nth$ 2 ?r) 0.0) then ?rg else (nth$ 1 ?r)))

(deffunction close-quarters-at "TRUE if a (cpa tcpa) pair is close quarters: CPA under cpa-danger,
  TCPA in [0, tcpa-danger)."
  (?r)
  (and (< (nth$ 1 ?r) ?*cpa-danger*) (>= (nth$ 2 ?r) 0.0) (< (nth$ 2 ?r) ?*tcpa-danger*)))

(deffunction stopping-cpa "Nearest approach (yd) of the contact while own ship, heading ?h at ?v kt,
  takes all way off: the smaller of stopped-cpa from where she is and from where her head reach
  leaves her, taken as ?v kt for tcpa-danger / 4 s (the oiler needs 342 s and 582 yd to stop from
  6 kt; the cruiser 44 s from 9 kt).  Stopping in a few seconds, as stopped-cpa alone assumes, let
  the oiler slide on into the cruiser's path (lake seed 101, collision after 2 h)."
  (?rg ?tb ?xh ?xs ?h ?v)
  (bind ?hr (* ?v ?*kt-yds* 0.25 ?*tcpa-danger*))
  (bind ?dx (- (* ?rg (sin (deg-rad ?tb))) (* ?hr (sin (deg-rad ?h)))))
  (bind ?dy (- (* ?rg (cos (deg-rad ?tb))) (* ?hr (cos (deg-rad ?h)))))
  (bind ?rg2 (sqrt (+ (* ?dx ?dx) (* ?dy ?dy))))
  (bind ?tb2 (if (> ?rg2 1.0e-6) then (norm360 (rad-deg (atan2 ?dx ?dy))) else 0.0))
  (min (stopped-cpa ?rg ?tb ?xh ?xs) (stopped-cpa ?rg2 ?tb2 ?xh ?xs)))

(defrule colreg-close-quarters-blocked-stop
  "Rule 8 e, beyond the seed: at close quarters, her avoiding turn blocked by shoal water
   (course-blocked), and taking all way off (stopping-cpa) passes the other at least cpa-danger / 2 off and
   cpa-danger / 4 farther than going on at the encounter's speed: stop.  Half speed only delayed her
   on the other's track: the cruiser, shoal to starboard, kept 9 kt and her shore turn to port took
   her into the oiler crossing ahead of her (lake seed 160, collision at 120 yd; stopped, the oiler
   would have passed 980 yd ahead).  A vessel being overtaken (acting alone, Rule 17) stops only
   when going on would pass inside cpa-danger / 2, the distance the stop itself must give: the
   oiler kept 12 kt, blocked, and the shore turned her across the carrier's bow (lake seed 115,
   0.9 yd; scenario lake-overtaken-blocked-stop), but stopped from 12 kt with the cruiser 3,164 yd
   off and passing 522 yd, she ran on 1,500 yd (stopping-cpa takes 506) into her path (seed 110,
   125 yd).  Not for a vessel that is herself stopped or nearly
   (not-acting-speed), nor when the other (in the same engine) has already stopped for her: one of
   the two has to keep way on (both stopped in the same cycle 4,344 yd apart)."
  (declare (salience ?*assess*))
  ?e <- (encounter (own ?o) (other ?c) (action steer) (state active) (speed ?s&:(> ?s 0.05))
                   (situation ?sit) (rules $?r))
  (course-blocked (own ?o) (other ?c))
  (ship (id ?o) (heading ?h) (speed ?v))
  (contact (own ?o) (other ?c) (cpa ?cpa&:(< ?cpa ?*cpa-danger*))
           (tcpa ?tc&:(and (>= ?tc 0.0) (< ?tc ?*tcpa-danger*)))
           (range ?rg) (true-bearing ?tb) (other-heading ?xh) (other-speed ?xs&:(> ?xs ?*not-acting-speed*)))
  (not (encounter (own ?c) (other ?o) (state active) (speed ?z&:(< ?z 0.05))))
  (test (>= (stopping-cpa ?rg ?tb ?xh ?xs ?h ?v) (* 0.5 ?*cpa-danger*)))
  (test (> (stopping-cpa ?rg ?tb ?xh ?xs ?h ?v)
           (+ (nth$ 1 (cpa-at ?rg ?tb ?xh ?xs ?h ?s)) (* 0.25 ?*cpa-danger*))))
  (test (or (neq ?sit overtaken) (< (nth$ 1 (cpa-at ?rg ?tb ?xh ?xs ?h ?s)) (* 0.5 ?*cpa-danger*))))
  =>
  (modify ?e (speed 0.0) (rules (add-rule ?r colreg-close-quarters-blocked-stop))))

(defrule colreg-stopped-past-get-under-way
  "Stopped for the other (colreg-close-quarters-blocked-stop, or a stop shared by colreg-slow-share)
   and she is past the CPA, opening: get
   under way again at slow-factor of the base speed until the encounter clears (stopped, the
   encounter of a give-way vessel clears only once the other is clear-range off) -- only when at
   that speed on her heading the two would not be at close quarters again (close-quarters-at): on
   a course parallel to the other's she stopped and went on every minute (lake seed 101)."
  (declare (salience ?*assess*))
  ?e <- (encounter (own ?o) (other ?c) (action steer) (state active) (speed ?s&:(< ?s 0.05))
                   (base-speed ?bs) (rules $?r&:(or (member$ colreg-close-quarters-blocked-stop ?r)
                                                    (member$ colreg-give-way-blocked-stop-for-stopping ?r)
                                                    (member$ colreg-slow-share ?r))))
  (ship (id ?o) (heading ?h))
  (contact (own ?o) (other ?c) (tcpa ?tc&:(< ?tc 0.0))
           (range ?rg) (true-bearing ?tb) (other-heading ?xh) (other-speed ?xs))
  (test (not (close-quarters-at (cpa-at ?rg ?tb ?xh ?xs ?h (max 1.0 (* ?bs ?*slow-factor*))))))
  =>
  (modify ?e (speed (max 1.0 (* ?bs ?*slow-factor*)))
          (rules (add-rule ?r colreg-stopped-past-get-under-way))))

;; Beyond the seed: getting under way from a stop next to a stopped ship must not take her into
;; her.  The oiler, stopped for the carrier in the west channel while the carrier stopped for her,
;; got under way first (her id sorts first) and swung 94 degrees to starboard onto her avoiding
;; course -- across the carrier's bearing, 1,400 yd off -- and into her (scenario
;; lake-giveway-stopping-aor).
(deffunction under-way-margin "Nearest approach (yd) to the stopped other, at range ?rg and true
  bearing ?tb, of a ship getting under way on heading ?h: 1e9 if the other is abaft her beam."
  (?rg ?tb ?h)
  (bind ?r (cpa-at ?rg ?tb 0.0 0.0 ?h 1.0))
  (if (< (nth$ 2 ?r) 0.0) then 1.0e9 else (nth$ 1 ?r)))

(deffunction under-way-course-clear "TRUE if a ship stopped on heading ?h may steer the encounter's
  course ?crs when she gets under way: the turn to it does not swing her bow across the stopped
  other's bearing ?tb, and on it she passes her at least cpa-danger off (under-way-margin)."
  (?rg ?tb ?h ?crs)
  (bind ?turn (angle-diff ?crs ?h))
  (bind ?rel (angle-diff ?tb ?h))
  (and (not (and (> (abs ?turn) ?*turn-settle*) (= (sign ?rel) (sign ?turn)) (<= (abs ?rel) (abs ?turn))))
       (>= (under-way-margin ?rg ?tb ?crs) ?*cpa-danger*)))

(deffunction other-under-way-margin "under-way-margin of the other ship ?c (in the same engine),
  stopped for ?o in her own encounter, from her facts; -1 without them."
  (?c ?o)
  (bind ?m -1.0)
  (do-for-fact ((?e encounter) (?k contact) (?s ship))
               (and (eq ?e:own ?c) (eq ?e:other ?o) (eq ?e:state active) (eq ?e:action steer)
                    (eq ?k:own ?c) (eq ?k:other ?o) (eq ?s:id ?c))
    (bind ?m (under-way-margin ?k:range ?k:true-bearing ?s:heading)))
  ?m)

(deffunction other-getting-under-way "TRUE if the other ship ?c (in the same engine) has already
  been ordered under way again in her encounter with ?o (its speed above 0): then ?o waits."
  (?c ?o)
  (any-factp ((?e encounter)) (and (eq ?e:own ?c) (eq ?e:other ?o) (eq ?e:state active) (>= ?e:speed 0.05))))

(deffunction first-under-way "TRUE if of two stopped ships the one with margin ?m (under-way-margin),
  the other's ?m2, gets under way: she passes at least cpa-danger off and the other does not, or
  both do and ?first (her id sorts first); neither does: the one passing farther off (?first on a
  tie), if at least cpa-danger / 2."
  (?m ?m2 ?first)
  (bind ?d ?*cpa-danger*)
  (if (>= ?m ?d) then (return (or ?first (< ?m2 ?d))))
  (and (< ?m2 ?d) (>= ?m (* 0.5 ?d)) (or (> ?m ?m2) (and (= ?m ?m2) ?first))))

(defrule colreg-both-stopped-get-under-way
  "Both ships have taken all way off for each other (they stopped in the same cycle): neither
   encounter would ever clear.  One gets under way again at slow-factor of her base speed (the one
   whose id sorts first, unless only the other passes clear on her heading: first-under-way; not
   once the other has been ordered under way), for
   the encounter's course where under-way-course-clear, else on her heading."
  (declare (salience ?*assess*))
  ?e <- (encounter (own ?o) (other ?c) (action steer) (state active) (speed ?s&:(< ?s 0.05))
                   (situation ?sit) (base-speed ?bs) (course ?crs) (alter ?a) (rules $?r))
  (ship (id ?o) (speed ?v&:(< ?v 0.5)) (heading ?h))
  (contact (own ?o) (other ?c) (other-speed ?xs&:(< ?xs 0.5)) (range ?rg) (true-bearing ?tb))
  (test (not (other-getting-under-way ?c ?o)))  ; (both went, the oiler first, the cruiser next: seed 28)
  (test (first-under-way (under-way-margin ?rg ?tb ?h) (other-under-way-margin ?c ?o) (< (str-compare ?o ?c) 0)))
  =>
  (bind ?go (under-way-course-clear ?rg ?tb ?h ?crs))
  (modify ?e (speed (max 1.0 (* ?bs ?*slow-factor*))) (course (if ?go then ?crs else ?h))
          (alter (if ?go then ?a else 0.0)) (rules (add-rule ?r colreg-both-stopped-get-under-way))))

(defrule colreg-base-speed-inherit
  "An encounter that began while another one (or a pending resume) had already slowed her takes
   the older one's base speed: the speed before any avoidance.  Otherwise each new encounter halved
   the already halved speed (18 -> 9 -> 4.5 kt) and the resume brought back a slow one."
  (declare (salience (+ ?*assess* 20)))
  ?e <- (encounter (own ?o) (state active) (since ?t) (base-speed ?b) (speed ?s))
  (or (encounter (own ?o) (state active) (since ?t0&:(< ?t0 ?t)) (base-speed ?b0&:(> ?b0 (+ ?b 0.05))))
      (resume (own ?o) (since ?t0&:(< ?t0 ?t)) (speed ?b0&:(> ?b0 (+ ?b 0.05)))))
  =>
  (modify ?e (base-speed ?b0) (speed (if (< ?s (- ?b 0.05)) then (* ?b0 ?*slow-factor*) else ?b0))))

(deffunction under-way-again "TRUE if an encounter's rules $?r got her under way again after a stop
  (colreg-stopped-past-get-under-way, colreg-both-stopped-get-under-way): such an encounter is
  neither slowed nor stopped again by another rule, which would undo the other's work without end."
  (?r)
  (or (member$ colreg-stopped-past-get-under-way ?r) (member$ colreg-both-stopped-get-under-way ?r)))

(defrule colreg-slow-share
  "One avoiding speed per ship: every avoiding encounter of hers takes the slowest.  With one
   encounter slowed and another not, the two intents (ranked by CPA) swapped the order between
   full and half speed every few seconds (lake seed 057: 9 <-> 4.5 kt for ten minutes).  A stop
   (colreg-close-quarters-blocked-stop) is shared too, but not into an encounter that has got her
   under way again after a stop (colreg-stopped-past-get-under-way, colreg-both-stopped-get-under-way):
   the sharing and the get-under-way undid each other without end (lake seeds 38, 52).  Not sharing
   a stop at all let an encounter that began while she was stopped order her base speed: the
   cruiser, stopped for the carrier, went ahead at 18 kt for a meeting with the oiler and into the
   carrier (lake seed 38, 111 yd; test_an_encounter_that_begins_while_she_is_stopped_for_another...)."
  (declare (salience ?*assess*))
  ?e <- (encounter (own ?o) (action steer) (state active) (speed ?s) (rules $?r))
  (encounter (own ?o) (action steer) (state active) (speed ?s0&:(< ?s0 (- ?s 0.05))))
  (test (or (>= ?s0 0.05)
            (not (under-way-again ?r))))
  =>
  (modify ?e (speed ?s0) (rules (add-rule ?r colreg-slow-share))))

;;; Beyond the seed: the other has stopped for her (colreg-close-quarters-blocked-stop judged her
;;; stop by own ship's heading at that moment), and own ship, the give-way vessel with her avoiding
;;; turn blocked, was let go on -- one of the two must keep way on.  But a ship stopping slides on
;;; her head reach: the oiler, stopped from 12 kt in the west channel, came to rest 1,580 yd on (a
;;; crash stop; stopping-cpa's tcpa-danger / 4 s would put it at 500), and the carrier, swinging
;;; onto the shore turn she had been given, went on at 7.5 kt into her (lake seed 82, collision at
;;; t = 4,545 s; scenario lake-giveway-stopping-aor).  So the give-way vessel judges the two paths:
;;; the other's from where she is to where she comes to rest, and her own to where she would come
;;; to rest, or on, on her ordered heading.
(deffunction head-reach "Head reach (yd) of a ship of class ?k taking all way off from ?v kt: ?v in
  yd/s times head-reach-time of her class (a crash stop, oodsim trial stop), tcpa-danger / 4 s for
  other classes."
  (?k ?v)
  (* ?v ?*kt-yds* (switch ?k (case CV then ?*head-reach-time-cv*) (case AOR then ?*head-reach-time-aor*)
                            (case CG then ?*head-reach-time-cg*) (default (* 0.25 ?*tcpa-danger*)))))

(deffunction point-segment "Distance (yd) from point (?px ?py) to the segment (?ax ?ay)-(?bx ?by)."
  (?px ?py ?ax ?ay ?bx ?by)
  (bind ?dx (- ?bx ?ax)) (bind ?dy (- ?by ?ay))
  (bind ?l2 (+ (* ?dx ?dx) (* ?dy ?dy)))
  (bind ?u (if (> ?l2 1.0e-9) then (/ (+ (* (- ?px ?ax) ?dx) (* (- ?py ?ay) ?dy)) ?l2) else 0.0))
  (bind ?u (max 0.0 (min 1.0 ?u)))
  (bind ?ex (- ?px (+ ?ax (* ?u ?dx)))) (bind ?ey (- ?py (+ ?ay (* ?u ?dy))))
  (sqrt (+ (* ?ex ?ex) (* ?ey ?ey))))

(deffunction paths-apart "Nearest distance (yd) between own path, from her position ?d yd on heading
  ?h, and the path of a contact at range ?rg and true bearing ?tb running ?xd yd on her heading ?xh
  (straight segments; 0 when they cross)."
  (?d ?h ?rg ?tb ?xh ?xd)
  (bind ?bx (* ?d (sin (deg-rad ?h)))) (bind ?by (* ?d (cos (deg-rad ?h))))
  (bind ?cx (* ?rg (sin (deg-rad ?tb)))) (bind ?cy (* ?rg (cos (deg-rad ?tb))))
  (bind ?ex (+ ?cx (* ?xd (sin (deg-rad ?xh))))) (bind ?ey (+ ?cy (* ?xd (cos (deg-rad ?xh)))))
  (bind ?den (- (* ?bx (- ?ey ?cy)) (* ?by (- ?ex ?cx))))
  (if (> (abs ?den) 1.0e-9) then
    (bind ?u (/ (- (* ?cx (- ?ey ?cy)) (* ?cy (- ?ex ?cx))) ?den))
    (bind ?w (/ (- (* ?cx ?by) (* ?cy ?bx)) ?den))
    (if (and (>= ?u 0.0) (<= ?u 1.0) (>= ?w 0.0) (<= ?w 1.0)) then (return 0.0)))
  (min (point-segment 0.0 0.0 ?cx ?cy ?ex ?ey) (point-segment ?bx ?by ?cx ?cy ?ex ?ey)
       (point-segment ?cx ?cy 0.0 0.0 ?bx ?by) (point-segment ?ex ?ey 0.0 0.0 ?bx ?by)))

(defrule colreg-give-way-blocked-stop-for-stopping
  "Rule 8 e, beyond the seed: the give-way vessel, her avoiding turn blocked (course-blocked), the
   other taking all way off for her (her encounter's speed 0) and closing: if going on (tcpa-act s at
   the encounter's speed on her ordered heading) passes the other's path to where she comes to rest
   (head-reach) inside cpa-danger, and stopping (her own head reach) keeps the paths cpa-danger / 4
   farther apart, stop too.  Not when overtaking: blocked-speed already holds her below the other's
   speed, and a stop there kept the carrier from the further turn that cleared the oiler stopped
   ahead of her (lake seed 115; scenario lake-overtaken-blocked-stop)."
  (declare (salience ?*assess*))
  ?e <- (encounter (own ?o) (other ?c) (role give-way) (action steer) (state active) (speed ?s&:(> ?s 0.05))
                   (situation ~overtaking) (rules $?r))
  (course-blocked (own ?o) (other ?c))
  (encounter (own ?c) (other ?o) (state active) (speed ?z&:(< ?z 0.05)))
  (ship (id ?o) (class ?k) (speed ?v) (ordered-heading ?oh))
  (contact (own ?o) (other ?c) (tcpa ?tc&:(>= ?tc 0.0)) (range ?rg) (true-bearing ?tb)
           (other-heading ?xh) (other-speed ?xs) (other-class ?xk))
  (test (not (under-way-again ?r)))
  (test (< (paths-apart (* ?s ?*kt-yds* ?*tcpa-act*) ?oh ?rg ?tb ?xh (head-reach ?xk ?xs)) ?*cpa-danger*))
  (test (> (paths-apart (head-reach ?k ?v) ?oh ?rg ?tb ?xh (head-reach ?xk ?xs))
           (+ (paths-apart (* ?s ?*kt-yds* ?*tcpa-act*) ?oh ?rg ?tb ?xh (head-reach ?xk ?xs))
              (* 0.25 ?*cpa-danger*))))
  =>
  (modify ?e (speed 0.0) (rules (add-rule ?r colreg-give-way-blocked-stop-for-stopping))))

;;; ---------------------------------------------------------------- end of an encounter
(deffunction resume-clears "TRUE if own ship steering ?h at ?s kt (the course she would resume)
  would pass the contact at least clear-range off, or is opening from her (TCPA < 0), or the CPA is
  tcpa-act or more away."
  (?rg ?tb ?xh ?xs ?h ?s)
  (bind ?r (cpa-at ?rg ?tb ?xh ?xs ?h ?s))
  (or (>= (nth$ 1 ?r) ?*clear-range*) (< (nth$ 2 ?r) 0.0) (>= (nth$ 2 ?r) ?*tcpa-act*)))

(defrule colreg-encounter-past-clear
  "Past CPA (TCPA < 0) and beyond clear-range: the encounter is over -- for the give-way vessel
   only when the course she would resume (the goal bearing, else the base course, at the base
   speed) passes the other at least clear-range off or opens from her; until then she keeps the
   avoiding course (Rules 8 d, 16: keep well clear until finally past and clear) instead of turning
   back across the vessel she is keeping out of the way of.  A stand-on vessel (holding, or having
   acted alone under Rule 17 a ii) is clear as soon as the CPA is past: keeping clear of her course
   and speed is the other's duty (Rule 17 d)."
  (declare (salience (+ ?*assess* 10)))
  ?e <- (encounter (own ?o) (other ?c) (state active) (role ?role) (base-heading ?bh) (base-speed ?bs))
  (contact (own ?o) (other ?c) (tcpa ?tc&:(< ?tc 0.0)) (range ?r&:(> ?r ?*clear-range*))
           (true-bearing ?tb) (other-heading ?xh) (other-speed ?xs))
  (ship (id ?o) (has-goal ?g) (goal-bearing ?gb))
  (test (or (eq ?role stand-on)
            (resume-clears ?r ?tb ?xh ?xs (if (eq ?g yes) then ?gb else ?bh) ?bs)))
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
  "Standing on and the give-way vessel has opened CPA beyond cpa-risk: nothing to hold any more."
  (declare (salience (+ ?*assess* 10)))
  ?e <- (encounter (own ?o) (other ?c) (action hold) (state active))
  (contact (own ?o) (other ?c) (cpa ?cpa&:(>= ?cpa ?*cpa-risk*)))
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

;;; ---------------------------------------------------------------- shoal water on the avoiding course
(defrule colreg-course-into-shore-flag
  "Beyond the seed (Rule 8 a, good seamanship): the avoiding course points at shore closer than
   get-no-closer-than (course-into-shore: the ray nearest the turn, or ahead for a small one; beyond
   the beam also her turn's fit and the nearest shore abaft the beam)."
  (declare (salience ?*assess*))
  (logical (encounter (own ?o) (other ?c) (action steer) (state active) (course ?crs))
           (ship (id ?o) (heading ?h) (tactical-diameter ?td))
           (shore (own ?o) (ahead-range ?a) (clear-port-90 ?p90) (clear-port-60 ?p60)
                  (clear-port-30 ?p30) (clear-stbd-30 ?s30) (clear-stbd-60 ?s60) (clear-stbd-90 ?s90)
                  (fwd-range ?f) (nearest-range ?nr)))
  (test (course-into-shore (angle-diff ?crs ?h) ?a ?p90 ?p60 ?p30 ?s30 ?s60 ?s90 ?nr ?f ?td (gnct ?td)))
  =>
  (assert (course-blocked (own ?o) (other ?c) (course ?crs))))

;;; ---------------------------------------------------------------- intents
(deffunction blocked-speed "Speed of a ship whose avoiding course is blocked by shoal water:
  slow-factor of the base speed; when overtaking, no faster than the other less not-acting-speed,
  so that she drops back astern instead of closing on her slowly for half an hour (lake seed 42:
  the cruiser at 9 kt behind the oiler at 6 kt in the west bay, collision)."
  (?sit ?bs ?xs)
  (if (eq ?sit overtaking)
      then (max 0.0 (min (* ?bs ?*slow-factor*) (- ?xs ?*not-acting-speed*)))
      else (* ?bs ?*slow-factor*)))

(defrule colreg-course-blocked-slow
  "The avoiding course would put her aground: take way off instead (blocked-speed),
   remembered in the encounter so that the speed does not flip back each time the flag drops (lake
   seed 26: 12 <-> 6 kt) -- unless slowing on her present heading brings the other closer.  Not
   when being overtaken: the overtaken vessel slowing only keeps the overtaking vessel alongside
   longer (seed 42); she keeps her speed (Rule 17 a i) and turns if she can."
  (declare (salience ?*assess*))
  ?e <- (encounter (own ?o) (other ?c) (action steer) (state active) (base-speed ?bs) (speed ?s)
                   (situation ?sit&~overtaken) (rules $?r))
  (course-blocked (own ?o) (other ?c))
  (ship (id ?o) (heading ?h))
  (contact (own ?o) (other ?c) (range ?rg) (true-bearing ?tb) (other-heading ?xh) (other-speed ?xs))
  (test (> ?s (+ (blocked-speed ?sit ?bs ?xs) (* 0.25 ?*not-acting-speed*))))  ; (0.5 kt steps: overtaking a
                                                                     ;  stopping ship, 60 orders of 0.05 kt)
  (test (not (under-way-again ?r)))  ; (slowing her again after she got under way looped, seed 24)
  (test (or (eq ?sit overtaking) (slow-helps ?rg ?tb ?xh ?xs ?h ?bs)))
  =>
  (modify ?e (speed (blocked-speed ?sit ?bs ?xs)) (rules (add-rule ?r colreg-course-blocked-slow))))

(defrule colreg-avoid-slow-instead
  "The avoiding course would put her aground: keep the heading at the encounter's speed (slowed by
   colreg-course-blocked-slow where that helps); the shore rules keep her off the shore."
  (declare (salience ?*collision*))
  (logical (encounter (own ?o) (other ?c) (action steer) (state active) (situation ?sit)
                      (course ?crs) (speed ?spd) (base-speed ?bs) (intent ?in) (rules $?r))
           (course-blocked (own ?o) (other ?c))
           (contact (own ?o) (other ?c) (range ?rg) (rel-bearing ?rb) (cpa ?cpa) (tcpa ?tc)))
  =>
  (assert (intent (own ?o) (level ?*collision*) (rank (threat-rank ?cpa ?tc)) (heading -1.0) (speed ?spd)
                  (rules (add-rule ?r colreg-avoid-slow-instead))
                  (why (str-cat (why-encounter ?sit ?c ?rb ?rg ?cpa ?tc ?in ?crs ?spd ?bs "")
                                "; course " (fmt-deg ?crs) " leads into shoal water, keep heading")))))

(defrule colreg-avoid-steer
  "Steer the avoiding course and speed; among several threats the smallest CPA ranks first, then
   the sooner one (no flip-flop between two threats on a tie)."
  (declare (salience ?*collision*))
  (logical (encounter (own ?o) (other ?c) (action steer) (state active) (situation ?sit)
                      (course ?crs) (speed ?spd) (base-speed ?bs) (intent ?in) (aim ?aim) (rules $?r))
           (not (course-blocked (own ?o) (other ?c)))
           (contact (own ?o) (other ?c) (range ?rg) (rel-bearing ?rb) (cpa ?cpa) (tcpa ?tc)))
  =>
  (assert (intent (own ?o) (level ?*collision*) (rank (threat-rank ?cpa ?tc)) (heading ?crs) (speed ?spd)
                  (rules (add-rule ?r colreg-avoid-steer))
                  (why-fn why-encounter) (why-args ?sit ?c ?rb ?rg ?cpa ?tc ?in ?crs ?spd ?bs ?aim))))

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
;;; alone, and outranks the stand-on vessel's hold and a contact not yet classified.  Turning from
;;; the chart alone turned ships across the bow of a contact (lake seed 6: the carrier's zone turn
;;; 54 degrees to starboard across the bow of the oiler she was passing starboard to starboard at
;;; 1,300 yd; collision).  These helpers let shoreline.clp keep its turns clear of contacts.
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
  nearer than on ?from (by more than 5 yd).  Not for contacts farther off: the cruiser's zone turn
  was set aside for a carrier 9,900 yd away, and the changed tracks grounded the oiler (lake seed 8)."
  (?o ?from ?to ?s)
  (bind ?c (nth$ 1 (contacts-cpa-min ?o ?to ?s ?*tcpa-act* (* 2.0 ?*cpa-risk*))))
  (and (< ?c ?*cpa-danger*) (< ?c (- (nth$ 1 (contacts-cpa-min ?o ?from ?s ?*tcpa-act* (* 2.0 ?*cpa-risk*))) 5.0))))

(deffunction shore-side-clear-of-contacts "Signed shore turn for ?o heading ?h at ?s kt: ?tu, or the
  open-side turn to the other side (open-turn-on) when ?tu would bring a contact closing within
  tcpa-stand-on inside cpa-danger (a CPA further off leaves COLREG time to act: the oiler turned
  toward the shore for a cruiser 10,000 yd off and grounded, lake seed 7), the other side's
  turning circle fits (turn-fits), its ray is clear beyond ?need (open water) and its turn passes
  every contact farther off (by cpa-danger / 4)."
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
