;;; shoreline.clp -- grounding avoidance (lake world): ?*shore* and ?*shore-open*, raised to
;;; ?*shore-emergency* (above COLREG) when the shore is inside shore-emergency-factor * the limit;
;;; there the open-side turn (emergency - 10) outranks a zone proposal (emergency - 20): close to the
;;; shore, turn where the water is open, not where the zone's centre or beacon lies.
;;;
;;; The seed's method: the shore along the dead-reckoning line (ahead-range), or the nearest shore
;;; point forward of the beam, closer than a "get no closer than" distance -> turn.  Here that
;;; distance scales with the ship's tactical diameter.  Where to turn comes from the zone rules
;;; (zones.clp asserts a `proposal`); a proposal that would turn toward land (the 30/60/90-degree
;;; ray nearest its heading is not clear) or barely turns is not taken, and the ship turns to the
;;; open side instead.

(defrule shore-ahead-near-flag
  "Shore along the heading closer than get-no-closer-than."
  (declare (salience ?*assess*))
  (logical (ship (id ?o) (tactical-diameter ?td))
           (shore (own ?o) (ahead-range ?a&:(< ?a (gnct ?td)))))
  =>
  (assert (shore-near (own ?o) (range ?a) (limit (gnct ?td)) (how ahead)
                      (rule shore-ahead-near-flag))))

(defrule shore-bow-near-flag
  "Shore forward of the beam closer than shore-bow-factor * get-no-closer-than, off the heading."
  (declare (salience ?*assess*))
  (logical (ship (id ?o) (tactical-diameter ?td))
           (shore (own ?o) (ahead-range ?a&:(>= ?a (gnct ?td)))
                  (fwd-range ?f&:(< ?f (* ?*shore-bow-factor* (gnct ?td))))))
  =>
  (assert (shore-near (own ?o) (range ?f) (limit (gnct ?td)) (how bow)
                      (rule shore-bow-near-flag))))

(defrule shore-flank-near-flag
  "Beyond the seed: shore on a 30-degree bow ray closer than shore-flank-factor * get-no-closer-than,
   the ship closing a shore at a shallow angle before it is ahead or near the bow."
  (declare (salience ?*assess*))
  (logical (ship (id ?o) (tactical-diameter ?td))
           (shore (own ?o) (ahead-range ?a&:(>= ?a (gnct ?td)))
                  (fwd-range ?f&:(>= ?f (* ?*shore-bow-factor* (gnct ?td))))
                  (clear-port-30 ?p30) (clear-stbd-30 ?s30))
           (test (< (min ?p30 ?s30) (* ?*shore-flank-factor* (gnct ?td)))))
  =>
  (assert (shore-near (own ?o) (range (min ?p30 ?s30)) (limit (gnct ?td)) (how flank)
                      (rule shore-flank-near-flag))))

(deffunction not-reversing "TRUE unless ?o is already in a shore turn (her ordered heading came
  from a shore rule, see shore-turn) the other way from turn ?tu: no flip-flop between shore turns."
  (?o ?heading ?ordered ?tu)
  (bind ?dir (turn-dir ?heading ?ordered))
  (or (= ?dir 0) (= ?dir (sign ?tu))
      (not (any-factp ((?f shore-turn))
                      (and (eq ?f:own ?o) (< (abs (angle-diff ?f:heading ?ordered)) 1.0))))))

(deffunction remember-shore-turn "Note the heading a shore rule asked ?o to steer (one fact per ship)
  and the speed ?from a shore stop took her from (-1: not stopped by the shore)."
  (?o ?heading ?from)
  (do-for-all-facts ((?f shore-turn)) (eq ?f:own ?o) (retract ?f))
  (assert (shore-turn (own ?o) (heading ?heading) (stopped-from ?from))))

(deffunction stop-distance "Yards of water ahead a ship of class ?cls needs to take all way off from
  ?v kt and lie her length ?len clear of the shore: her head reach (head-reach, her class's crash
  stop) plus her length."
  (?cls ?v ?len)
  (+ (head-reach ?cls ?v) ?len))

;; Beyond the seed (Rule 8 e): a stop is the last resort when no turn fits, and it must be ordered
;; while she can still stop: her head reach, not her advance, says how far off.  And a stop is held
;; only while it is needed: once stopping is not needed at the speed she was stopped from, she gets
;; under way again (shore-stop-release) -- docs/incidents.md, 'Shore and zone rules': stopped
;; inside her head reach and never under way again.
(deffunction shore-stop-needed "TRUE when a ship of class ?cls at ?v kt, ?len yd long, must take way
  off for a shore turn to side ?side (+1 starboard, -1 port): the shore ahead ?ahead is inside her
  stopping distance (stop-distance) and that turn's path does not fit (turn-fits)."
  (?side ?ahead ?p90 ?p60 ?p30 ?s30 ?s60 ?s90 ?td ?cls ?v ?len)
  (and (< ?ahead (stop-distance ?cls ?v ?len))
       (not (turn-fits ?side ?p90 ?p60 ?p30 ?s30 ?s60 ?s90 ?td))))

(deffunction shore-open-turn "Signed open-side turn (deg) for ?o at ?s kt swinging at ?rate deg/s:
  a ship swinging to the side she is ordered to turn to, whose swing fits (swing-fits), turns on to
  that side (open-turn-on) -- whichever rule ordered the turn; else the open-side turn (open-side-turn),
  moved to the other side when it would turn her toward a contact (shore-side-clear-of-contacts,
  collision.clp); if that would reverse a shore turn under way (not-reversing), the open-side turn
  on the side she is turning to, as far as her path reaches (reachable-turn): a turn under way is re-evaluated on its own
  side, not dropped -- unless it is ending (less than shore-turn-ending to go), her turn to that
  side does not fit and the other side's does (fitting-side).
  (create$ turn chart-turn): chart-turn is the turn the chart alone gave when a contact moved it."
  (?o ?heading ?ordered ?s ?rate ?ahead ?p90 ?p60 ?p30 ?s30 ?s60 ?s90 ?need ?td ?away)
  (bind ?dir (turn-dir ?heading ?ordered))
  (if (and (<> ?dir 0) (swing-fits ?dir ?rate ?s ?p90 ?p60 ?p30 ?s30 ?s60 ?s90)) then
    (bind ?tu (open-turn-on ?dir ?p90 ?p60 ?p30 ?s30 ?s60 ?s90 ?need))
    (return (create$ ?tu ?tu)))
  (bind ?tu0 (open-side-turn ?ahead ?p90 ?p60 ?p30 ?s30 ?s60 ?s90 ?need ?td ?away))
  (bind ?tu (shore-side-clear-of-contacts ?o ?heading ?s ?tu0 ?p90 ?p60 ?p30 ?s30 ?s60 ?s90 ?need ?td))
  (if (or (not-reversing ?o ?heading ?ordered ?tu)
          (and (< (abs (angle-diff ?heading ?ordered)) ?*shore-turn-ending*)
               (= (fitting-side ?ahead ?p90 ?p60 ?p30 ?s30 ?s60 ?s90 ?need ?td) (sign ?tu))))
   then (create$ ?tu ?tu0)
   else (bind ?tu (reachable-turn ?dir ?p90 ?p60 ?p30 ?s30 ?s60 ?s90 ?need ?td))
        (create$ ?tu ?tu)))

(deffunction why-shore-proposal "Why of taking a zone proposal (its own why, or made from its why-fn)."
  (?rg ?how ?lim ?ph ?sp ?pw ?pwf $?pwa)
  (if (neq ?pwf nil) then (bind ?pw (funcall ?pwf (expand$ ?pwa))))
  (format nil "shore %s yd %s (limit %s yd); %s → steer %s" (fmt-yd ?rg) ?how (fmt-yd ?lim) ?pw (fmt-deg ?ph)))

(deffunction why-shore-open "Why of an open-side shore turn."
  (?rg ?how ?lim ?tu ?target ?stop ?sp ?a ?o ?h ?v ?tu0)
  (format nil "shore %s yd %s (limit %s yd) → turn %d° to %s, open side, steer %s%s%s"
          (fmt-yd ?rg) ?how (fmt-yd ?lim) (integer (abs ?tu)) (if (> ?tu 0.0) then "starboard" else "port")
          (fmt-deg ?target) (why-shore-contact ?o ?h ?v ?tu0 ?tu)
          (if (>= ?stop 0.0) then (format nil "; %s yd ahead, her turn does not fit: stop" (fmt-yd ?a)) else "")))

;; Beyond the seed: a channel beacon may lie abaft her beam, where a clear beam ray says nothing of
;; her turn: a beacon turn over 90 degrees must fit her turning circle (docs/incidents.md, 'Shore and
;; zone rules': beacon abaft the beam).
(deffunction beacon-turn-fits "TRUE if a channel-beacon turn ?tu (deg signed) is at most 90 degrees,
  or her turn to that side fits (turn-fits)."
  (?tu ?p90 ?p60 ?p30 ?s30 ?s60 ?s90 ?td)
  (or (<= (abs ?tu) 90.0) (turn-fits (sign ?tu) ?p90 ?p60 ?p30 ?s30 ?s60 ?s90 ?td)))

(defrule shore-near-steer-proposal
  "Shore near and the zone's turn leads to open water (the ray nearest its heading clear beyond
   shore-clear-factor * the limit), or is a channel beacon whose ray is clear beyond the limit and,
   for a turn over 90 degrees, whose turn fits (beacon-turn-fits): take the zone's heading."
  (declare (salience ?*shore*))
  (logical (shore-near (own ?o) (range ?rg) (limit ?lim) (how ?how) (rule ?fr))
           (proposal (own ?o) (heading ?ph) (turn ?tu) (trusted ?tr) (rule ?pr) (why ?pw) (why-fn ?pwf)
                     (why-args $?pwa))
           (shore (own ?o) (ahead-range ?a) (clear-port-90 ?p90) (clear-port-60 ?p60)
                  (clear-port-30 ?p30) (clear-stbd-30 ?s30) (clear-stbd-60 ?s60) (clear-stbd-90 ?s90))
           (ship (id ?o) (heading ?h) (ordered-heading ?oh) (ordered-speed ?os) (speed ?v) (tactical-diameter ?td))
           (test (not-reversing ?o ?h ?oh ?tu))
           (test (or (eq ?tr yes) (not (turn-into-contact ?o ?oh ?ph ?v))))
           (test (if (eq ?tr yes)
                  then (and (>= (ray-at ?tu ?a ?p90 ?p60 ?p30 ?s30 ?s60 ?s90) ?lim)
                            (beacon-turn-fits ?tu ?p90 ?p60 ?p30 ?s30 ?s60 ?s90 ?td))
                  else (and (>= (abs ?tu) ?*shore-min-turn*)
                            (>= (ray-toward ?tu ?p90 ?p60 ?p30 ?s30 ?s60 ?s90)
                                (* ?*shore-clear-factor* ?lim))))))
  =>
  (bind ?hd (shore-steer-or-keep ?h ?oh ?ph ?a ?p90 ?p60 ?p30 ?s30 ?s60 ?s90
                                 (if (eq ?tr yes) then ?lim else (* ?*shore-clear-factor* ?lim))
                                 (* ?*shore-stop-factor* ?td)))
  (bind ?sp -1.0)
  (assert (intent (own ?o) (level (shore-level ?rg ?lim ?*shore* 20)) (heading ?hd)
                  (speed ?sp)
                  (rules ?fr ?pr shore-near-steer-proposal)
                  (why-fn why-shore-proposal) (why-args ?rg ?how ?lim ?ph ?sp ?pw ?pwf ?pwa))))

(defrule shore-near-steer-open-side
  "Shore near: turn 30, 60 or 90 degrees toward the side with open water (ray-cast clear ranges);
   outranked by a usable zone proposal."
  (declare (salience ?*shore-open*))
  (logical (shore-near (own ?o) (range ?rg) (limit ?lim) (how ?how) (rule ?fr))
           (shore (own ?o) (ahead-range ?a) (fwd-range ?f) (fwd-rel-bearing ?fr-rel)
                  (clear-port-90 ?p90) (clear-port-60 ?p60)
                  (clear-port-30 ?p30) (clear-stbd-30 ?s30) (clear-stbd-60 ?s60) (clear-stbd-90 ?s90))
           (ship (id ?o) (class ?c) (heading ?h) (ordered-heading ?oh) (ordered-speed ?os) (speed ?v)
                 (length ?len) (tactical-diameter ?td) (turn-rate ?rate)))
  =>
  (bind ?ot (shore-open-turn ?o ?h ?oh ?v ?rate ?a ?p90 ?p60 ?p30 ?s30 ?s60 ?s90 (* ?*shore-clear-factor* ?lim) ?td
                             (shore-away-side ?f ?fr-rel ?lim)))
  (bind ?tu (nth$ 1 ?ot))
  (bind ?tu0 (nth$ 2 ?ot))
  ;; the shore ahead inside her advance: the whole 90 degrees at once (the rudder held over, not
  ;; eased at each 30-degree step), and stop if that turn's circle does not fit
  (if (< ?a (* ?*shore-stop-factor* ?td)) then (bind ?tu (* (sign ?tu) 90.0)) (bind ?tu0 (* (sign ?tu0) 90.0)))
  (bind ?stop (if (and (not (swing-fits (sign ?tu) ?rate ?v ?p90 ?p60 ?p30 ?s30 ?s60 ?s90))
                        (shore-stop-needed (sign ?tu) ?a ?p90 ?p60 ?p30 ?s30 ?s60 ?s90 ?td ?c ?v ?len))
               then 0.0 else -1.0))
  (bind ?sp ?stop)
  (bind ?target (norm360 (+ ?h ?tu)))
  (assert (intent (own ?o) (level (shore-level ?rg ?lim ?*shore-open* 10))
                  (heading (shore-steer-or-keep ?h ?oh ?target ?a ?p90 ?p60 ?p30 ?s30 ?s60 ?s90
                                                (* ?*shore-clear-factor* ?lim) (* ?*shore-stop-factor* ?td)))
                  (speed ?sp)
                  (rules ?fr shore-near-steer-open-side)
                  (why-fn why-shore-open) (why-args ?rg ?how ?lim ?tu ?target ?stop ?sp ?a ?o ?h ?v ?tu0))))

(defrule shore-stop-release
  "Stopped by a shore rule: get under way again at the speed she was stopped from once, at that
   speed, no stop is needed -- the shore ahead beyond her stopping distance (stop-distance), or
   beyond her advance (shore-stop-factor * TD: from rest she runs on that far before she turns)
   with a turn that fits either side -- a stop is held only while it is needed, with or without
   the shore near (stopped, she swings her bow to open water)."
  (declare (salience ?*shore-open*))
  (logical (shore-turn (own ?o) (stopped-from ?rs&:(> ?rs 0.0)))
           (ship (id ?o) (class ?c) (ordered-speed ?os&:(< ?os 0.05)) (length ?len) (tactical-diameter ?td))
           (shore (own ?o) (ahead-range ?a) (clear-port-90 ?p90) (clear-port-60 ?p60)
                  (clear-port-30 ?p30) (clear-stbd-30 ?s30) (clear-stbd-60 ?s60) (clear-stbd-90 ?s90)))
  (test (or (>= ?a (stop-distance ?c ?rs ?len))
            (and (>= ?a (* ?*shore-stop-factor* ?td))
                 (or (turn-fits 1 ?p90 ?p60 ?p30 ?s30 ?s60 ?s90 ?td)
                     (turn-fits -1 ?p90 ?p60 ?p30 ?s30 ?s60 ?s90 ?td)))))
  =>
  (assert (intent (own ?o) (level (- ?*shore-open* 1)) (heading -1.0) (speed ?rs)
                  (rules shore-stop-release)
                  (why (format nil "stopped for the shore; %s yd ahead%s: under way again at %s kt"
                               (fmt-yd ?a) (if (< ?a (stop-distance ?c ?rs ?len)) then ", her turn fits" else "")
                               (fmt-kt ?rs))))))

(defrule shore-turn-memory
  "Each order keeps the shore-turn memory true (not logical: it outlives the shore facts).  One given
   by a shore rule: remember its heading, so that a later shore turn does not reverse it while it is
   under way, and, for a stop, the speed she was stopped from (shore-stop-release; under way again,
   the stop is forgotten).  One with a heading from any other rule (COLREG, resume, zone, transit):
   forget the shore turn, it is no longer under way -- kept, it makes a later order to the same
   heading look like a shore turn, which not-reversing then holds to its side, fitting or not
   (docs/incidents.md, 'Shore and zone rules': a stale shore-turn memory)."
  (declare (salience (- ?*select* 10)))
  (order (ship ?o) (heading ?h) (speed ?s) (rules $? ?last))
  (ship (id ?o) (ordered-heading ?oh) (ordered-speed ?os))
  =>
  (if (member$ ?last (create$ shore-near-steer-proposal shore-near-steer-open-side shore-stop-release)) then
    (bind ?from -1.0)
    (do-for-fact ((?f shore-turn)) (eq ?f:own ?o) (bind ?from ?f:stopped-from))
    (if (and (>= ?s 0.0) (< ?s 0.05) (> ?os 0.05)) then (bind ?from ?os))
    (if (>= ?s 0.05) then (bind ?from -1.0))
    (remember-shore-turn ?o (if (>= ?h 0.0) then ?h else ?oh) ?from)
   else (if (>= ?h 0.0) then (do-for-all-facts ((?f shore-turn)) (eq ?f:own ?o) (retract ?f)))))
