;;; templates.clp -- the fact interface of the oodsim Officer of the Deck (OOD).
;;;
;;; Loaded first, before every rule file (built-in or user).  Units: yards, knots, seconds,
;;; degrees true in [0, 360) unless a slot says "signed" (then [-180, 180), + = starboard).
;;; Facts in (ship, contact, shore, zone) belong to Python: they are modified in place each
;;; decision cycle and retracted when their entity or pair disappears.  Conclusions and memory
;;; (risk, encounter, resume, shore-near, proposal, arrived, intent) belong to the rules.
;;; Orders out: rules assert `intent` facts (one per concern that wants the helm); the rule
;;; ood-select-intent turns the highest intent of each ship into one `order`, which Python reads
;;; and retracts.  A user rule may also assert an `order` directly.

;;; ---------------------------------------------------------------- priorities (one place)
;;; Intent levels; also used as rule saliences so that assessment fires before action.
(defglobal
  ?*assess* = 1000      ; conclusions and memory: risk, encounters, shore-near, zone proposals
  ?*shore-emergency* = 450 ; grounding imminent (shore inside shore-emergency-factor * gnct):
                        ; the certain danger before the possible one (beyond the seed)
  ?*collision* = 400    ; COLREG: give-way steering, stand-on acting alone, close quarters
  ?*shore* = 300        ; grounding avoidance: a zone proposal that is open water
  ?*shore-open* = 290   ; grounding avoidance: turn to the open side (ray-cast clear ranges)
  ?*hold* = 250         ; stand-on vessel keeps her course and speed (Rule 17 a i)
  ?*zone* = 200         ; zone or box rules acting on their own
  ?*resume* = 150       ; back to the course or goal held before an encounter
  ?*transit* = 100      ; mission: steer for the goal, slow down and stop there
  ?*select* = -1000)    ; ood-select-intent: after every other rule

;;; ---------------------------------------------------------------- time
(defglobal ?*now* = 0.0)          ; s, simulation time of this decision cycle (set by Python)

;;; ---------------------------------------------------------------- tunable numbers
;;; Defaults mirror oodsim.ood.params.DEFAULT_PARAMS; Python redefines every one of these when
;;; the engine starts (before the rule files), so a user rule file loaded later can override.
(defglobal
  ?*act-range* = 12000.0      ; yd: contacts farther than this are not assessed for risk
  ?*cpa-risk* = 2000.0        ; yd: CPA under this, TCPA in (0, tcpa-act): closing = risk of collision
  ?*tcpa-act* = 900.0         ; s: act on a risk when TCPA is under this
  ?*cpa-danger* = 800.0       ; yd: close quarters: slow down, stand-on vessel acts
  ?*tcpa-danger* = 300.0      ; s: close quarters when TCPA is under this
  ?*tcpa-stand-on* = 420.0    ; s: stand-on vessel acts alone when CPA < cpa-risk and TCPA < this
  ?*clear-range* = 2500.0     ; yd: past CPA (TCPA < 0) and farther than this = clear
  ?*no-intercept* = 1.0e8     ; yd: intercept-range at or over this = no intercept fwd of both beams
  ?*meet-sector* = 10.0       ; deg: half-width of the head-on sector (bearing and target angle)
  ?*stern-sector* = 112.5     ; deg rel: 112.5-247.5 is the stern sector (22.5 abaft the beam)
  ?*alter* = 30.0             ; deg: smallest alteration (Rule 8, readily apparent; the seed's 30)
  ?*not-acting-turn* = 10.0   ; deg: give-way vessel that changed course less than this ...
  ?*not-acting-speed* = 2.0   ; kt: ... and speed less than this is not keeping clear
  ?*turn-settle* = 5.0        ; deg: within this of the ordered heading = turn finished
  ?*colav-replan* = 5.0       ; s: the avoidance plans are made again this often (colav-clock)
  ?*gnct-factor* = 2.0        ; get-no-closer-than = max(gnct-min, gnct-factor * tactical diameter)
  ?*gnct-min* = 600.0         ; yd
  ?*shore-bow-factor* = 0.5   ; shore fwd of the beam nearer than this * gnct also counts as near
  ?*shore-flank-factor* = 0.8 ; shore on a 30-degree bow ray nearer than this * gnct: near too
  ?*shore-emergency-factor* = 0.5 ; shore nearer than this * gnct: shore avoidance outranks COLREG
  ?*stand-on-wait* = 60.0     ; s: the stand-on vessel gives the give-way vessel this long to act
  ?*shore-clear-factor* = 1.5 ; a side is open when its ray is clear beyond this * gnct
  ?*shore-min-turn* = 10.0    ; deg: a zone proposal turning less than this is not used
  ?*shore-fit-factor* = 1.2   ; her turning path fits a side when its 30/60/90 rays clear this * TD * 1.1/1.15/1.0
  ?*shore-stop-factor* = 0.75 ; x TD: her advance (about TD/2) + a margin: shore ahead nearer ->
                              ; the whole 90 degrees at once, not eased
  ?*shore-away-min-rel* = 5.0 ; deg: a near shore point further off the bow than this decides the
                              ; side of an open-side turn when both circles fit or neither (away)
  ?*shore-swing-min-rate* = 0.25 ; deg/s: a ship swinging at least this fast is in her turn (swing-fits)
  ?*shore-turn-ending* = 15.0 ; deg: a shore turn with less than this to go may be reversed to the
                              ; side whose turn fits when hers does not
  ?*zone-divisor* = 3.0       ; zones I-III: turn = centre relative bearing / divisor (seed)
  ?*beacon-d-from* = 340.0    ; deg true: headings from here ...
  ?*beacon-d-to* = 160.0      ; ... to here steer at beacon D in zones IV-V, else beacon F
  ?*goal-tolerance* = 2.0     ; deg: steer for the goal when off its bearing by more than this
  ?*goal-slow-range* = 2000.0 ; yd: slow down inside this range of the goal
  ?*goal-slow-speed* = 5.0    ; kt
  ?*goal-arrive* = 200.0)     ; yd: stop inside this range of the goal

;;; ---------------------------------------------------------------- facts in (Python owns)
(deftemplate ship "A surface ship this cycle."
  (slot id (type SYMBOL))                      ; e.g. CG-52
  (slot class (type SYMBOL) (default OTHER))   ; CG, CV, AOR, ...
  (slot x (type FLOAT) (default 0.0))          ; yd east
  (slot y (type FLOAT) (default 0.0))          ; yd north
  (slot heading (type FLOAT) (default 0.0))    ; deg true
  (slot speed (type FLOAT) (default 0.0))      ; kt through the water
  (slot ordered-heading (type FLOAT) (default 0.0))   ; deg true, the helmsman's order
  (slot ordered-speed (type FLOAT) (default 0.0))     ; kt, the engine order
  (slot max-speed (type FLOAT) (default 30.0))        ; kt
  (slot length (type FLOAT) (default 180.0))          ; yd
  (slot tactical-diameter (type FLOAT) (default 1000.0)) ; yd, at standard rudder
  (slot has-goal (type SYMBOL) (allowed-symbols no yes) (default no))
  (slot goal-x (type FLOAT) (default 0.0))            ; yd east
  (slot goal-y (type FLOAT) (default 0.0))            ; yd north
  (slot goal-bearing (type FLOAT) (default 0.0))      ; deg true from the ship to the goal
  (slot goal-range (type FLOAT) (default 1.0e9))      ; yd
  (slot turn-rate (type FLOAT) (default 0.0)))        ; deg/s, + = swinging to starboard

(deftemplate contact "Another ship seen from own ship (one fact per ordered pair in range)."
  (slot own (type SYMBOL))
  (slot other (type SYMBOL))
  (slot range (type FLOAT))                    ; yd
  (slot true-bearing (type FLOAT))             ; deg true, own -> other
  (slot rel-bearing (type FLOAT))              ; deg relative to own heading, 0-180 starboard
  (slot target-angle (type FLOAT))             ; deg: own ship's relative bearing seen from other
  (slot cpa (type FLOAT))                      ; yd, closest point of approach
  (slot tcpa (type FLOAT))                     ; s to CPA; negative = opening (CPA is past)
  (slot intercept-range (type FLOAT) (default 1.0e9)) ; yd to the course-line crossing when it
                                               ; lies forward of both beams, else 1e9 (seed)
  (slot other-heading (type FLOAT))            ; deg true
  (slot other-speed (type FLOAT))              ; kt
  (slot other-class (type SYMBOL) (default OTHER)))

(deftemplate shore "Shoreline hazards around own ship (lake world)."
  (slot own (type SYMBOL))
  (slot ahead-range (type FLOAT) (default 1.0e9))  ; yd along the heading to the first shore
                                                   ; crossing within look-ahead, else 1e9
  (slot fwd-range (type FLOAT) (default 1.0e9))    ; yd to the nearest shore point forward of the
                                                   ; beam (seed: 080-280 rel dropped)
  (slot fwd-rel-bearing (type FLOAT) (default 0.0)) ; deg relative of that point
  (slot clear-port-90 (type FLOAT) (default 1.0e9)) ; yd of open water on the ray at 270 rel
  (slot clear-port-60 (type FLOAT) (default 1.0e9)) ; ... at 300 rel
  (slot clear-port-30 (type FLOAT) (default 1.0e9)) ; ... at 330 rel
  (slot clear-stbd-30 (type FLOAT) (default 1.0e9)) ; ... at 030 rel
  (slot clear-stbd-60 (type FLOAT) (default 1.0e9)) ; ... at 060 rel
  (slot clear-stbd-90 (type FLOAT) (default 1.0e9)) ; ... at 090 rel
  (slot nearest-range (type FLOAT) (default 1.0e9))) ; yd to the nearest shore in any direction

(deftemplate zone "The lake maneuvering zone own ship is in."
  (slot own (type SYMBOL))
  (slot name (type SYMBOL) (allowed-symbols none I II III IV V) (default none))
  (slot center-rel-bearing (type FLOAT) (default 0.0)) ; deg, signed (-180..180, + = starboard)
                                                       ; to the zone's centre
  (slot beacon-d-true-bearing (type FLOAT) (default 0.0)) ; deg true to beacon D
  (slot beacon-f-true-bearing (type FLOAT) (default 0.0))) ; deg true to beacon F

(deftemplate command "A pending user command (viewer or scenario); rules retract what they handle."
  (slot entity (type SYMBOL))                 ; who is ordered, e.g. HELO-1 or CG-52
  (slot order (type SYMBOL))                  ; helo: land | hover | launch; ship: fire
  (slot on (type SYMBOL) (default nil))       ; the ship or target it refers to
  (slot t (type FLOAT) (default 0.0)))        ; s, when it was given

(deftemplate class-default "An order that goes to a ship of this class when a command names no ship
  (the class file's [air_ops] default_for; made at load from the class registry)."
  (slot order (type SYMBOL))                  ; land | hover | fire
  (slot class (type SYMBOL)))                 ; e.g. CV

;;; ---------------------------------------------------------------- conclusions and memory (rules own)
(deftemplate risk "Risk of collision with a contact this cycle (logical: lives with the contact)."
  (slot own (type SYMBOL)) (slot other (type SYMBOL)))

(deftemplate encounter "A COLREG encounter remembered across cycles until the contact is clear."
  (slot own (type SYMBOL))
  (slot other (type SYMBOL))
  (slot situation (type SYMBOL)
        (allowed-symbols meeting crossing overtaking overtaken close-quarters))
  (slot role (type SYMBOL) (allowed-symbols give-way stand-on))
  (slot action (type SYMBOL) (allowed-symbols steer hold))  ; hold = stand on
  (slot base-heading (type FLOAT))            ; deg true: ordered heading when it began
  (slot base-speed (type FLOAT))              ; kt: ordered speed when it began
  (slot other-heading (type FLOAT) (default 0.0)) ; deg true: the other's heading when it began (every classifier sets it)
  (slot other-speed (type FLOAT) (default 0.0))   ; kt: the other's speed when it began
  (slot course (type FLOAT))                  ; deg true: the avoiding course
  (slot speed (type FLOAT))                   ; kt: the avoiding speed
  (slot alter (type FLOAT) (default 0.0))     ; deg: course - base-heading, to starboard
  (slot since (type FLOAT) (default 0.0))     ; s
  (slot acted (type FLOAT) (default 0.0))     ; s: when it became one to act on (action steer)
  (slot state (type SYMBOL) (allowed-symbols active clear) (default active))
  (slot intent (type STRING) (default ""))    ; e.g. "give way"
  (slot aim (type STRING) (default ""))       ; e.g. "to pass astern"
  (multislot rules (type SYMBOL)))            ; rules that shaped it, first = the classifier

(deftemplate plan "The manoeuvre colav-plan chose for own ship's encounters (memory until re-planned)."
  (slot own (type SYMBOL))
  (slot tick (type INTEGER) (default -1))    ; colav-clock tick it was made in (-1: plan again)
  (slot made (type FLOAT) (default 0.0))     ; s
  (slot course (type FLOAT))                 ; deg true
  (slot speed (type FLOAT))                  ; kt
  (slot offset (type FLOAT) (default 0.0))   ; deg from the course held before, + = starboard
  (slot factor (type FLOAT) (default 1.0))   ; of the speed held before
  (slot why (type STRING) (default ""))      ; the situation, the manoeuvre and what it beat
  (multislot rules (type SYMBOL)))

(deftemplate colav-clock "Python asserts it in the first decision cycle and advances the tick every colav-replan
  seconds: the plans are made again."
  (slot tick (type INTEGER) (default 0)))

(deftemplate resume "After an encounter: go back to this course and speed (or the goal)."
  (slot own (type SYMBOL))
  (slot heading (type FLOAT))                 ; deg true
  (slot speed (type FLOAT))                   ; kt
  (slot other (type SYMBOL))                  ; the contact that is clear
  (slot course (type SYMBOL) (allowed-symbols yes no) (default yes)) ; no = only the speed
  (slot since (type FLOAT) (default 0.0)))

(deftemplate shore-near "Shore closer than get-no-closer-than (logical)."
  (slot own (type SYMBOL))
  (slot range (type FLOAT))                   ; yd: the range that triggered it
  (slot limit (type FLOAT))                   ; yd: get-no-closer-than for this ship
  (slot how (type SYMBOL) (allowed-symbols ahead bow flank))
  (slot rule (type SYMBOL)))                  ; the rule that raised it

(deftemplate shore-turn "The heading a shore rule last asked a ship to steer (memory)."
  (slot own (type SYMBOL))
  (slot heading (type FLOAT))                 ; deg true
  (slot stopped-from (type FLOAT) (default -1.0))) ; kt: a shore rule stopped her from this speed
                                              ; (-1: she is not stopped by the shore)

(deftemplate proposal "Where a zone rule would turn when the shore is near (logical)."
  (slot own (type SYMBOL))
  (slot heading (type FLOAT))                 ; deg true
  (slot turn (type FLOAT))                    ; deg signed, + = starboard (heading - own heading)
  (slot trusted (type SYMBOL) (allowed-symbols no yes) (default no)) ; channel beacons: yes
  (slot rule (type SYMBOL))
  (slot why (type STRING) (default ""))
  (slot why-fn (type SYMBOL) (default nil))  ; or the why made when used, as for an intent
  (multislot why-args))

(deftemplate arrived "Own ship reached this goal."
  (slot own (type SYMBOL)) (slot goal-x (type FLOAT)) (slot goal-y (type FLOAT)))

(deftemplate slow-risk "Slowing to goal-slow-speed near the goal would bring this contact into risk of
  collision, closer than at the present speed (logical): keep the speed for now (transit.clp)."
  (slot own (type SYMBOL))
  (slot other (type SYMBOL))
  (slot cpa (type FLOAT))                     ; yd: CPA at goal-slow-speed on the goal bearing
  (slot tcpa (type FLOAT))                    ; s: its TCPA
  (slot cpa-now (type FLOAT)))                ; yd: CPA at the present ordered speed, same heading

;;; ---------------------------------------------------------------- orders out
(deftemplate intent "A concern that wants the helm (logical); the highest level per ship wins."
  (slot own (type SYMBOL))
  (slot level (type INTEGER))                 ; one of the priority globals above
  (slot rank (type FLOAT) (default 0.0))      ; tie-break within a level, smaller first (CPA, yd)
  (slot heading (type FLOAT) (default -1.0))  ; deg true; -1 = keep the ordered heading
  (slot speed (type FLOAT) (default -1.0))    ; kt; -1 = keep the ordered speed
  (multislot rules (type SYMBOL))
  (slot why (type STRING) (default ""))
  ;; or the why made only if the intent becomes an order: (funcall why-fn (expand$ why-args)).
  ;; Formatting a why is the dearest part of a rule that re-fires on every contact update.
  (slot why-fn (type SYMBOL) (default nil))
  (multislot why-args))

(deftemplate order "At most one per ship per cycle; Python reads and retracts it."
  (slot ship (type SYMBOL))
  (slot heading (type FLOAT) (default -1.0))  ; deg true; -1 = keep the ordered heading
  (slot speed (type FLOAT) (default -1.0))    ; kt; -1 = keep the ordered speed
  (slot priority (type INTEGER) (default 0))  ; when several: highest wins, then first asserted
  (slot rule (type SYMBOL) (default nil))     ; convenience for one-rule orders
  (multislot rules (type SYMBOL))             ; rules that fired for it
  (slot why (type STRING) (default "")))      ; one line, with the numbers

;;; ---------------------------------------------------------------- helpers (no trigonometry)
(deffunction norm360 "Degrees to [0, 360)."
  (?a)
  (bind ?r (mod ?a 360.0))
  (if (< ?r 0.0) then (bind ?r (+ ?r 360.0)))
  (if (>= ?r 360.0) then 0.0 else ?r))

;;; The four below are norm360's arithmetic written out: they run in rule patterns, every time a
;;; ship or contact fact changes, and a deffunction call costs more than the arithmetic.

(deffunction norm180 "Degrees to [-180, 180): signed, + = clockwise/starboard (norm360 (+ ?a 180)) - 180."
  (?a)
  (bind ?r (mod (+ ?a 180.0) 360.0))
  (if (< ?r 0.0) then (bind ?r (+ ?r 360.0)))
  (if (>= ?r 360.0) then -180.0 else (- ?r 180.0)))

(deffunction angle-diff "Short-way turn from ?from to ?to, deg signed: (norm180 (- ?to ?from))."
  (?to ?from)
  (bind ?r (mod (+ (- ?to ?from) 180.0) 360.0))
  (if (< ?r 0.0) then (bind ?r (+ ?r 360.0)))
  (if (>= ?r 360.0) then -180.0 else (- ?r 180.0)))

(deffunction in-sector "TRUE if ?a lies clockwise from ?from to ?to (deg; each as norm360 makes it)."
  (?a ?from ?to)
  (bind ?a (mod ?a 360.0)) (if (< ?a 0.0) then (bind ?a (+ ?a 360.0))) (if (>= ?a 360.0) then (bind ?a 0.0))
  (bind ?from (mod ?from 360.0)) (if (< ?from 0.0) then (bind ?from (+ ?from 360.0)))
  (if (>= ?from 360.0) then (bind ?from 0.0))
  (bind ?to (mod ?to 360.0)) (if (< ?to 0.0) then (bind ?to (+ ?to 360.0))) (if (>= ?to 360.0) then (bind ?to 0.0))
  (if (<= ?from ?to) then (and (>= ?a ?from) (<= ?a ?to))
   else (or (>= ?a ?from) (<= ?a ?to))))

(deffunction near-ahead "TRUE if relative bearing ?rel is within +-?half of the bow: (abs (norm180 ?rel))."
  (?rel ?half)
  (bind ?r (mod (+ ?rel 180.0) 360.0))
  (if (< ?r 0.0) then (bind ?r (+ ?r 360.0)))
  (<= (abs (if (>= ?r 360.0) then -180.0 else (- ?r 180.0))) ?half))

(deffunction turn-dir "+1 turning to starboard, -1 to port, 0 steady."
  (?heading ?ordered)
  (bind ?d (angle-diff ?ordered ?heading))
  (if (> ?d ?*turn-settle*) then 1 else (if (< ?d (- 0 ?*turn-settle*)) then -1 else 0)))

(deffunction sign "+1, -1 or 0."
  (?x) (if (> ?x 0) then 1 else (if (< ?x 0) then -1 else 0)))

(deffunction gnct "Get-no-closer-than distance (yd) for a ship of tactical diameter ?td."
  (?td)
  (max ?*gnct-min* (* ?*gnct-factor* ?td)))

(deffunction open-turn-on "Signed turn (deg) to side ?side (+1 starboard, -1 port): the smallest of
  30/60/90 whose ray is clear beyond ?need, else 90."
  (?side ?p90 ?p60 ?p30 ?s30 ?s60 ?s90 ?need)
  (if (> ?side 0)
   then (if (>= ?s30 ?need) then 30.0 else (if (>= ?s60 ?need) then 60.0 else 90.0))
   else (if (>= ?p30 ?need) then -30.0 else (if (>= ?p60 ?need) then -60.0 else -90.0))))

;; Beyond the seed: her real path in a turn, not a circle from where she is.  The rudder takes time
;; to bite, so she runs on about half a TD before the circle begins: the turning trials give an
;; advance of 0.96 TD for every class at any speed (CV 1,202 yd of a 1,255-yd TD at 7.5 kt), a
;; transfer of 0.46 TD at 90 degrees.  That path (a run of advance - TD/2, then a circle of diameter
;; TD) crosses the 30-degree ray at 1.12 TD (about where she has turned 90 degrees), the 60-degree
;; ray at 1.13 TD (turned 170) and the beam at TD.  A circle from her position (TD * sin b: 0.5 TD
;; on the 30-degree ray) is not her path: it passes a point of land her advance reaches
;; (docs/incidents.md, 'Shore and zone rules': her turning path, not a circle).
(deffunction turn-fits "TRUE if a turn to side ?side (+1 starboard, -1 port) fits a ship of tactical
  diameter ?td: the 30/60/90-degree rays on that side clear shore-fit-factor * ?td * 1.1, 1.15 and 1.0
  (where her turning path, advance 0.96 TD, crosses them)."
  (?side ?p90 ?p60 ?p30 ?s30 ?s60 ?s90 ?td)
  (bind ?m (* ?*shore-fit-factor* ?td))
  (if (> ?side 0)
   then (and (>= ?s30 (* 1.1 ?m)) (>= ?s60 (* 1.15 ?m)) (>= ?s90 ?m))
   else (and (>= ?p30 (* 1.1 ?m)) (>= ?p60 (* 1.15 ?m)) (>= ?p90 ?m))))

;; Beyond the seed: a turn of 30 or 60 degrees onto open water does not sweep the whole circle that
;; turn-fits checks.  Her path (a run of advance - TD/2, then the circle) turned 60 degrees is 0.93 TD
;; out at 16 degrees, and its straight leg crosses the 30-degree ray 1.3 TD out; turned 30, 0.71 TD
;; ahead.  When no whole turn fits either side, such a shorter turn whose path fits decides the side,
;; not a whole turn away onto a shore inside her head reach (docs/incidents.md, 'Shore and zone
;; rules': a shorter turn onto open water).
(deffunction clears-turned-60 "TRUE if a 30-degree ray ?r30 clears where her path turned 60 degrees
  crosses it: beyond 1.3 * shore-fit-factor * ?td."
  (?r30 ?td)
  (>= ?r30 (* 1.3 ?*shore-fit-factor* ?td)))

;; Beyond the seed: a ray clear from where she is says nothing of the water her path crosses to
;; reach it.  A heading is open to her only when her turning path reaches it: a 30-degree turn always
;; (the least turn; her speed is decided by shore-stop-speed), a 60-degree one when the 30-degree ray
;; clears where her path turned 60 crosses it (clears-turned-60), the whole 90 when her turning path
;; fits (turn-fits).  A ray clear beyond the need past a face her turn sweeps across is not open
;; water; and when no reachable ray is clear beyond the need, the one with the most water: a turn
;; toward a nearer shore than another would leaves her less room to turn again (docs/incidents.md,
;; 'Shore and zone rules': the whole 90 onto the far shore; a turn under way swept onto the face;
;; a turn widened onto the island).
(deffunction reachable-turn "Signed turn (deg) to side ?side (+1 starboard, -1 port), fresh or
  under way: of the 30/60/90-degree turns her path reaches (30 always, 60 when clears-turned-60,
  90 when turn-fits), the smallest whose ray is clear beyond ?need, else the one whose ray is clear
  farthest (the wider on a tie)."
  (?side ?p90 ?p60 ?p30 ?s30 ?s60 ?s90 ?need ?td)
  (bind ?r30 (if (> ?side 0) then ?s30 else ?p30))
  (bind ?r60 (if (clears-turned-60 ?r30 ?td) then (if (> ?side 0) then ?s60 else ?p60) else -1.0))
  (bind ?r90 (if (turn-fits ?side ?p90 ?p60 ?p30 ?s30 ?s60 ?s90 ?td) then (if (> ?side 0) then ?s90 else ?p90)
              else -1.0))
  (bind ?b (if (>= ?r30 ?need) then 30.0 else (if (>= ?r60 ?need) then 60.0 else (if (>= ?r90 ?need) then 90.0
            else (if (and (> ?r30 ?r60) (> ?r30 ?r90)) then 30.0 else (if (> ?r60 ?r90) then 60.0 else 90.0))))))
  (* (if (> ?side 0) then 1.0 else -1.0) ?b))

(deffunction open-turn-fits "TRUE if a turn of 30 or 60 degrees to side ?side (+1 starboard, -1 port)
  onto a ray clear beyond ?need fits her path: the shore ahead ?ahead beyond shore-fit-factor * ?td
  and, for 60 degrees, the 30-degree ray beyond where her path crosses it (clears-turned-60)."
  (?side ?ahead ?p60 ?p30 ?s30 ?s60 ?need ?td)
  (bind ?m (* ?*shore-fit-factor* ?td))
  (bind ?r30 (if (> ?side 0) then ?s30 else ?p30))
  (bind ?r60 (if (> ?side 0) then ?s60 else ?p60))
  (and (>= ?ahead ?m) (or (>= ?r30 ?need) (and (>= ?r60 ?need) (clears-turned-60 ?r30 ?td)))))

(deffunction fitting-side "+1 (starboard) or -1 (port) when a turn to that side fits and one to the
  other does not: the whole 90 degrees (turn-fits), or when that fits neither side, a turn of 30 or
  60 onto open water (open-turn-fits); else 0 (both or neither)."
  (?ahead ?p90 ?p60 ?p30 ?s30 ?s60 ?s90 ?need ?td)
  (bind ?fs (turn-fits 1 ?p90 ?p60 ?p30 ?s30 ?s60 ?s90 ?td))
  (bind ?fp (turn-fits -1 ?p90 ?p60 ?p30 ?s30 ?s60 ?s90 ?td))
  (if (and (not ?fs) (not ?fp)) then
    (bind ?fs (open-turn-fits 1 ?ahead ?p60 ?p30 ?s30 ?s60 ?need ?td))
    (bind ?fp (open-turn-fits -1 ?ahead ?p60 ?p30 ?s30 ?s60 ?need ?td)))
  (if (and ?fs (not ?fp)) then 1 else (if (and ?fp (not ?fs)) then -1 else 0)))

(deffunction open-side-turn "Signed turn (deg) toward the side whose turn fits (fitting-side),
  or, when both or neither fit, side ?away when it is not 0 (+1 starboard, -1 port: away from a near
  point of land on the bow, see shore-away-side), else the side with more open water: the smallest
  of the 30/60/90-degree turns her path reaches whose ray is clear beyond ?need, else the one clear
  farthest (reachable-turn)."
  (?ahead ?p90 ?p60 ?p30 ?s30 ?s60 ?s90 ?need ?td ?away)
  (bind ?side (fitting-side ?ahead ?p90 ?p60 ?p30 ?s30 ?s60 ?s90 ?need ?td))
  (reachable-turn (if (<> ?side 0) then ?side
                  else (if (<> ?away 0) then ?away
                  else (if (>= (max ?s30 ?s60 ?s90) (max ?p30 ?p60 ?p90)) then 1 else -1)))
                  ?p90 ?p60 ?p30 ?s30 ?s60 ?s90 ?need ?td))

;; Beyond the seed: a ship already swinging is on her circle.  turn-fits assumes she starts from a
;; steady course (a run of half a TD before the circle); a ship turning at r deg/s at v kt is on a
;; circle of radius R = v / r from where she is, which crosses the ray b degrees off her bow at
;; 2 R sin b.  When that circle fits, a shore turn back against her swing only lets the swing carry
;; her on toward the point she was turning from (docs/incidents.md, 'Shore and zone rules': a swing
;; carried onto the island).
(deffunction swing-fits "TRUE if she swings to side ?side (+1 starboard, -1 port) at ?rate deg/s
  (signed, at least shore-swing-min-rate) and the circle of radius ?speed / ?rate from where she is
  fits: the 30/60/90-degree rays on that side clear shore-fit-factor * 2 R sin b."
  (?side ?rate ?speed ?p90 ?p60 ?p30 ?s30 ?s60 ?s90)
  (if (or (<> (sign ?rate) ?side) (< (abs ?rate) ?*shore-swing-min-rate*)) then (return FALSE))
  (bind ?d (* ?*shore-fit-factor* 2.0 (/ (* ?speed 0.5626) (deg-rad (abs ?rate)))))
  (if (> ?side 0)
   then (and (>= ?s30 (* 0.5 ?d)) (>= ?s60 (* 0.866 ?d)) (>= ?s90 ?d))
   else (and (>= ?p30 (* 0.5 ?d)) (>= ?p60 (* 0.866 ?d)) (>= ?p90 ?d))))

;; Beyond the seed: the longest ray may be a beam ray sliding past the point of land that raised
;; the alarm; turning to that side swings her bow across the point, and her advance carries her onto
;; it.  When both circles fit (or neither), turn away from the nearest shore point forward of the
;; beam if it is inside the limit (docs/incidents.md, 'Shore and zone rules': the island's NW corner).
(deffunction shore-away-side "+1 (starboard) or -1 (port): away from the nearest shore point
  forward of the beam (?fwd yd at ?fwd-rel deg relative) when it is nearer than ?lim and more than
  shore-away-min-rel degrees off the bow; else 0."
  (?fwd ?fwd-rel ?lim)
  (bind ?r (norm180 ?fwd-rel))
  (if (and (< ?fwd ?lim) (> (abs ?r) ?*shore-away-min-rel*)) then (- 0 (sign ?r)) else 0))

(deffunction ray-toward "Clear range (yd) toward a signed turn ?tu from the 30/60/90-degree rays on
  that side: the ray itself at 30/60/90, the shorter of the two rays either side in between."
  (?tu ?p90 ?p60 ?p30 ?s30 ?s60 ?s90)
  (bind ?a (abs ?tu))
  (bind ?r30 (if (> ?tu 0.0) then ?s30 else ?p30))
  (bind ?r60 (if (> ?tu 0.0) then ?s60 else ?p60))
  (bind ?r90 (if (> ?tu 0.0) then ?s90 else ?p90))
  (if (<= ?a 30.0) then ?r30
   else (if (< ?a 60.0) then (min ?r30 ?r60)
   else (if (<= ?a 60.0) then ?r60
   else (if (< ?a 90.0) then (min ?r60 ?r90) else ?r90)))))


(deffunction shore-level "Intent level of a shore turn: ?*shore-emergency* (minus ?below) when the
  shore is inside shore-emergency-factor * the limit, else ?normal."
  (?range ?limit ?normal ?below)
  (if (< ?range (* ?*shore-emergency-factor* ?limit)) then (- ?*shore-emergency* ?below) else ?normal))

(deffunction ray-at "Clear range (yd) toward a signed turn ?tu: ahead for turns under 15 degrees,
  else the nearest 30/60/90-degree ray."
  (?tu ?ahead ?p90 ?p60 ?p30 ?s30 ?s60 ?s90)
  (if (< (abs ?tu) 15.0) then ?ahead else (ray-toward ?tu ?p90 ?p60 ?p30 ?s30 ?s60 ?s90)))

(deffunction fmt-yd "Yards as an integer with thousands separators: 3,200."
  (?yd)
  (bind ?n (integer (round ?yd)))
  (if (< ?n 0) then (return (str-cat "-" (fmt-yd (- 0 ?n)))))
  (if (< ?n 1000) then (return (str-cat ?n)))
  (str-cat (fmt-yd (div ?n 1000)) "," (format nil "%03d" (mod ?n 1000))))

(deffunction fmt-deg "Degrees as three digits: 045."
  (?d)
  (format nil "%03d" (mod (integer (round (norm360 ?d))) 360)))

(deffunction fmt-min "Seconds as minutes with one decimal: 6.1."
  (?s) (format nil "%.1f" (/ ?s 60.0)))

(deffunction fmt-kt "Knots with one decimal."
  (?k) (format nil "%.1f" ?k))

(deffunction add-rule "The rule list ?rules with ?r appended once."
  (?rules ?r) (if (member$ ?r ?rules) then ?rules else (create$ ?rules ?r)))

(deffunction steer-or-keep "?target, unless the ship is already turning toward it or her
  ordered heading is within goal-tolerance of it: then the ordered heading (no new order)."
  (?heading ?ordered ?target)
  (bind ?dir (turn-dir ?heading ?ordered))
  (if (and (<> ?dir 0) (= ?dir (sign (angle-diff ?target ?heading)))) then (return ?ordered))
  (if (<= (abs (angle-diff ?target ?ordered)) ?*goal-tolerance*) then ?ordered else (norm360 ?target)))

(deffunction ray-nearest "Clear range (yd) on the ray nearest a signed relative bearing ?rel: ahead
  (under 15 degrees), else the 30/60/90-degree ray on that side nearest to it."
  (?rel ?ahead ?p90 ?p60 ?p30 ?s30 ?s60 ?s90)
  (bind ?a (abs ?rel))
  (if (< ?a 15.0) then (return ?ahead))
  (if (< ?a 45.0) then (return (if (> ?rel 0.0) then ?s30 else ?p30)))
  (if (< ?a 75.0) then (return (if (> ?rel 0.0) then ?s60 else ?p60)))
  (if (> ?rel 0.0) then ?s90 else ?p90))

;; Beyond the seed: a shore turn under way is kept only while it still leads to open water.  A
;; ship swinging toward an ordered heading whose ray is blocked (her advance carried her toward a
;; point of land the ray from where she started cleared) is re-evaluated like a ship on a steady
;; heading: the turn is extended to ?target, the open side from where she is now.  And she does not
;; steady up inside her advance: with the shore ahead nearer than ?advance and less than 30 degrees
;; to go, her ordered heading lies between the blocked ahead ray and the 30-degree ray, which sees
;; past a shore face she is converging on at a fine angle (docs/incidents.md, 'Shore and zone rules':
;; steadied inside her advance).
(deffunction shore-steer-or-keep "Like steer-or-keep for a shore turn: a turn under way toward ?target
  is kept only if her ordered heading turns at least as far (or 75 degrees or more: no wider ray to
  look along), or the ray nearest the ordered heading
  (ray-nearest, from the present heading) is clear beyond ?need, or the ray toward ?target is not
  (widening would lead nowhere open) -- and not when the shore ahead is nearer than ?advance with
  less than 30 degrees to go and the ray toward ?target is longer than the shore ahead;
  else ?target (a wider turn toward open water)."
  (?heading ?ordered ?target ?ahead ?p90 ?p60 ?p30 ?s30 ?s60 ?s90 ?need ?advance)
  (bind ?dir (turn-dir ?heading ?ordered))
  (bind ?rel (angle-diff ?ordered ?heading))
  (bind ?trel (angle-diff ?target ?heading))
  (if (and (<> ?dir 0) (= ?dir (sign ?trel))
           (not (and (< ?ahead ?advance) (< (abs ?rel) 75.0) (> (abs ?trel) (abs ?rel))
                     (> (ray-nearest ?trel ?ahead ?p90 ?p60 ?p30 ?s30 ?s60 ?s90) ?ahead)))
           (or (>= (abs ?rel) (min 75.0 (abs ?trel)))
               (>= (ray-nearest ?rel ?ahead ?p90 ?p60 ?p30 ?s30 ?s60 ?s90) ?need)
               (< (ray-nearest ?trel ?ahead ?p90 ?p60 ?p30 ?s30 ?s60 ?s90) ?need)))
   then (return ?ordered))
  (if (<= (abs (angle-diff ?target ?ordered)) ?*goal-tolerance*) then ?ordered else (norm360 ?target)))

(deffunction ood-take-orders "Every order as one flat list (ship heading speed priority rule
  n-rules rules... why), retracted: Python reads them in one call."
  ()
  (bind ?out (create$))
  (do-for-all-facts ((?f order)) TRUE
    (bind ?out (create$ ?out ?f:ship ?f:heading ?f:speed ?f:priority ?f:rule
                        (length$ ?f:rules) ?f:rules ?f:why))
    (retract ?f))
  ?out)

;;; ---------------------------------------------------------------- the one order per ship
(defrule ood-select-intent
  "The highest intent (then the smallest rank) of each ship becomes its order, if it changes
   her ordered heading or speed (a hold intent only keeps lower ones out)."
  (declare (salience ?*select*))
  (intent (own ?o) (level ?l) (rank ?k) (heading ?h) (speed ?s) (rules $?r) (why ?w) (why-fn ?wf)
          (why-args $?wa))
  (not (intent (own ?o) (level ?l2&:(> ?l2 ?l))))
  (not (intent (own ?o) (level ?l) (rank ?k2&:(< ?k2 ?k))))
  (ship (id ?o) (ordered-heading ?oh) (ordered-speed ?os))
  (test (or (and (>= ?h 0.0) (> (abs (angle-diff ?h ?oh)) 0.05))
            (and (>= ?s 0.0) (> (abs (- ?s ?os)) 0.005))))
  =>
  (if (neq ?wf nil) then (bind ?w (funcall ?wf (expand$ ?wa))))
  (assert (order (ship ?o) (heading ?h) (speed ?s) (priority ?l) (rules ?r) (why ?w))))

;; Heading and speed are chosen apart: an intent that leaves the speed alone (-1, a shore turn, say)
;; does not freeze it.  The speed is the highest intent's that sets one, if that one sets only a
;; speed (a hold or a plan sets both: its speed is not put on another's course) -- or if she lies
;; stopped and it asks for way on: a turn needs way on (docs/incidents.md, 'Shore and zone rules':
;; stopped inside her head reach and never under way again).  A stop the higher concern needs is
;; its own speed, 0, and keeps her stopped.
(defrule ood-select-speed
  "The highest intent of a ship that sets a speed (then the smallest rank) gives her speed when a
   higher intent leaves the speed alone, if it sets only a speed (a speed chosen with a course, a
   plan's, goes with that course and is not put on another's) or she lies stopped and it asks for
   way on -- a ship stopped for an encounter beside the shore gets under way again when the
   encounter ends or its plan goes on, though the shore turn still holds the helm."
  (declare (salience (- ?*select* 1)))
  (intent (own ?o) (level ?l) (rank ?k) (heading ?h) (speed ?s&:(>= ?s 0.0)) (rules $?r)
          (why ?w) (why-fn ?wf) (why-args $?wa))
  (not (intent (own ?o) (level ?l2&:(> ?l2 ?l)) (speed ?s2&:(>= ?s2 0.0))))
  (not (intent (own ?o) (level ?l) (rank ?k2&:(< ?k2 ?k)) (speed ?s3&:(>= ?s3 0.0))))
  (exists (intent (own ?o) (level ?l4&:(> ?l4 ?l))))
  (ship (id ?o) (ordered-speed ?os&:(> (abs (- ?s ?os)) 0.005)))
  (test (or (< ?h 0.0) (and (< ?os 0.05) (> ?s 0.0))))
  =>
  (if (neq ?wf nil) then (bind ?w (funcall ?wf (expand$ ?wa))))
  (if (not (any-factp ((?d order)) (eq ?d:ship ?o))) then
    (assert (order (ship ?o) (speed ?s) (priority ?l) (rules ?r) (why (str-cat "speed: " ?w))))
   else  ; the cycle's order (ood-select-intent's, or a user's that left the speed alone) gets it
    (do-for-fact ((?d order)) (and (eq ?d:ship ?o) (< ?d:speed 0.0))
      (modify ?d (speed ?s) (rules (create$ ?d:rules ?r)) (why (str-cat ?d:why "; speed: " ?w))))))

;;; ================================================================ box world, helicopter, missile
;;; (issue 4; rules in box.clp, helo.clp, missile.clp).  Python owns box, helo, deck, missile and
;;; threat facts (geometry precomputed: bearings, ranges, deck-frame offsets, line-of-sight rates);
;;; the rules own box-turn, helo-task, missile-turn, missile-pitch and write air-intent, launch and
;;; notice facts.  Air entities get their orders through air-intent -> air-intent-select-order ->
;;; air-order (Python reads and retracts them), beside the ships' intent -> order.

(defglobal
  ?*air* = 500          ; helicopter task and missile guidance intents (air entities only)
  ?*kt-yds* = 0.56261)  ; yd/s in one knot (1852 m / 0.9144 m / 3600 s): not tunable

;;; ---------------------------------------------------------------- what-if geometry (ship rules)
;;; The contact slots give CPA and TCPA on the present courses and speeds (Python); these give them
;;; for a course and speed own ship might take (a resumed course, a slower speed), from the same
;;; contact slots.  Used by collision.clp and transit.clp.
(deffunction cpa-at "CPA (yd) and TCPA (s) of a contact at range ?rg and true bearing ?tb, heading ?xh
  at ?xs kt, if own ship steered ?h at ?s kt: (create$ cpa tcpa).  Straight-line relative motion, as
  Python's contact slots (TCPA 0 without relative motion)."
  (?rg ?tb ?xh ?xs ?h ?s)
  (bind ?dx (* ?rg (sin (deg-rad ?tb))))
  (bind ?dy (* ?rg (cos (deg-rad ?tb))))
  (bind ?vx (* ?*kt-yds* (- (* ?xs (sin (deg-rad ?xh))) (* ?s (sin (deg-rad ?h))))))
  (bind ?vy (* ?*kt-yds* (- (* ?xs (cos (deg-rad ?xh))) (* ?s (cos (deg-rad ?h))))))
  (bind ?v2 (+ (* ?vx ?vx) (* ?vy ?vy)))
  (bind ?t (if (> ?v2 1.0e-9) then (/ (- 0.0 (+ (* ?dx ?vx) (* ?dy ?vy))) ?v2) else 0.0))
  (bind ?cx (+ ?dx (* ?vx ?t)))
  (bind ?cy (+ ?dy (* ?vy ?t)))
  (create$ (sqrt (+ (* ?cx ?cx) (* ?cy ?cy))) ?t))

(deffunction risk-at "TRUE if CPA ?cpa (yd) and TCPA ?tc (s) are a risk of collision (as colreg-contact-risk-flag)."
  (?cpa ?tc)
  (and (< ?cpa ?*cpa-risk*) (> ?tc 0.0) (< ?tc ?*tcpa-act*)))

(defglobal
  ?*box-margin* = 1500.0        ; yd: depth of the ships' eight edge boxes inside the area
  ?*box-helo-margin* = 3000.0   ; yd: depth of the helicopter's (larger) edge boxes
  ?*box-tolerance* = 45.0       ; deg: ordered heading within this of the box's inward heading = on station
  ?*box-max-left* = 150.0       ; deg: largest left turn in one order (longer ones go in stages)
  ?*box-table* = 1.0            ; 1 = the seed's bearing/range collision table, 0 = off (COLREG instead)
  ?*box-collision-range* = 3000.0 ; yd: flag range dead ahead; each sector of the table scales it
  ?*box-avoid-turn* = 60.0      ; deg: turn this far away from a flagged contact (again while flagged)
  ?*helo-speed-factor* = 3.0    ; approach at this times the ship's speed (seed) ...
  ?*helo-min-approach* = 40.0   ; kt: ... and at least this fast
  ?*helo-approach-height* = 40.0 ; yd above the deck while approaching or going around
  ?*helo-close-time* = 8.0      ; s: closing speed on the aim point = range / this near her (Python)
  ?*helo-align* = 15.0          ; deg: heading matched when within this of the ship's
  ?*helo-goaround-speed* = 60.0 ; kt: going around to the approach point astern
  ?*helo-astern* = 600.0        ; yd: the approach point this far astern of the aim point (Python)
  ?*helo-astern-capture* = 150.0 ; yd: approach point reached inside this
  ?*helo-station-time* = 10.0   ; s: over the deck, close the along-deck offset in about this time
  ?*helo-lateral-gain* = 1.0    ; deg of heading per yd of athwartships offset over the deck ...
  ?*helo-lateral-max* = 20.0    ; deg: ... at most
  ?*helo-touchdown* = 1.0       ; yd above the deck = on deck (ride mode engages)
  ?*helo-hover-height* = 15.0   ; yd above the deck when hovering over a ship
  ?*helo-launch-altitude* = 150.0 ; yd: climb to this after a launch ...
  ?*helo-launch-speed* = 100.0  ; kt: ... and accelerate to this, then fly the box rules
  ?*helo-launch-tolerance* = 5.0 ; yd and kt: preset values reached within this
  ?*missile-pn* = 0.0           ; 1 = proportional navigation after the pitch-over, 0 = tail chase
  ?*missile-pn-capture* = 20.0  ; deg: PN takes over when the flight path is this close to the LOS
  ?*missile-nav-gain* = 4.0)    ; N of PN: turn rates = N x line-of-sight rates

;;; ---------------------------------------------------------------- facts in (Python owns)
(deftemplate box "Where an entity is in the box world's operating area (cell none = clear of the edges)."
  (slot own (type SYMBOL))
  (slot kind (type SYMBOL) (allowed-symbols ship helo) (default ship))
  (slot cell (type SYMBOL) (allowed-symbols none NW N NE E SE S SW W) (default none)) ; edge box
  (slot heading (type FLOAT) (default 0.0))          ; deg true
  (slot ordered-heading (type FLOAT) (default 0.0))) ; deg true

(deftemplate helo "A helicopter this cycle (ordered values: what it was last told)."
  (slot id (type SYMBOL))
  (slot x (type FLOAT) (default 0.0)) (slot y (type FLOAT) (default 0.0))
  (slot z (type FLOAT) (default 0.0))                ; yd above the sea
  (slot heading (type FLOAT) (default 0.0))          ; deg true
  (slot speed (type FLOAT) (default 0.0))            ; kt
  (slot ordered-heading (type FLOAT) (default 0.0))
  (slot ordered-speed (type FLOAT) (default 0.0))
  (slot ordered-altitude (type FLOAT) (default 0.0)) ; yd
  (slot mode (type SYMBOL) (allowed-symbols fly ride hover) (default fly)) ; as last ordered
  (slot riding (type SYMBOL) (allowed-symbols no yes) (default no)))       ; on a deck now

(deftemplate deck "A ship's flight deck seen from a helicopter (one per helo and ship)."
  (slot helo (type SYMBOL))
  (slot ship (type SYMBOL))
  (slot class (type SYMBOL) (default OTHER))
  (slot bearing (type FLOAT) (default 0.0))          ; deg true helo -> the deck's aim point
  (slot range (type FLOAT) (default 1.0e9))          ; yd, horizontal
  (slot fwd (type FLOAT) (default 0.0))              ; yd: helo ahead of the aim point (deck frame)
  (slot stbd (type FLOAT) (default 0.0))             ; yd: helo to starboard of it
  (slot z (type FLOAT) (default 0.0))                ; yd: deck height above the sea
  (slot ship-heading (type FLOAT) (default 0.0))     ; deg true
  (slot ship-speed (type FLOAT) (default 0.0))       ; kt
  (slot heading-error (type FLOAT) (default 0.0))    ; deg signed: ship heading - helo heading
  (slot over (type SYMBOL) (allowed-symbols no yes) (default no)) ; inside the deck footprint (x-y)
  (slot astern-bearing (type FLOAT) (default 0.0))   ; deg true to the approach point astern
  (slot astern-range (type FLOAT) (default 1.0e9))   ; yd
  (slot intercept-heading (type FLOAT) (default 0.0)) ; deg true and kt of the velocity that keeps hers and
  (slot intercept-speed (type FLOAT) (default 0.0)))  ; closes on the aim point (helo-speed-factor x her
                                                      ; speed far out, range / helo-close-time near)

(deftemplate missile "A SAM in flight and its target's line of sight."
  (slot id (type SYMBOL))
  (slot target (type SYMBOL))
  (slot phase (type SYMBOL) (allowed-symbols boost guided) (default boost))
  (slot heading (type FLOAT) (default 0.0))          ; deg true of the flight path
  (slot pitch (type FLOAT) (default 90.0))           ; deg, flight-path elevation
  (slot speed (type FLOAT) (default 0.0))            ; kt
  (slot target-bearing (type FLOAT) (default 0.0))   ; deg true missile -> target
  (slot target-elevation (type FLOAT) (default 0.0)) ; deg
  (slot target-range (type FLOAT) (default 1.0e9))   ; yd (slant)
  (slot bearing-rate (type FLOAT) (default 0.0))     ; deg/s of the line of sight
  (slot elevation-rate (type FLOAT) (default 0.0))   ; deg/s
  (slot closing (type FLOAT) (default 0.0))          ; yd/s
  (slot los-off (type FLOAT) (default 180.0))        ; deg between flight path and line of sight
  (slot time (type FLOAT) (default 0.0)))            ; s since launch

(deftemplate threat "A hostile air entity seen from a ship (fire control picture)."
  (slot own (type SYMBOL)) (slot other (type SYMBOL))
  (slot class (type SYMBOL) (default AIR))
  (slot range (type FLOAT) (default 1.0e9))          ; yd, slant
  (slot bearing (type FLOAT) (default 0.0))          ; deg true
  (slot elevation (type FLOAT) (default 0.0)))       ; deg

(deftemplate box-cell "One of the eight edge boxes (numbered 1-8 clockwise from NW, as the seed's eight
  rules): the heading that points back toward the centre."
  (slot cell (type SYMBOL)) (slot number (type INTEGER)) (slot inward (type FLOAT)))

;;; ---------------------------------------------------------------- conclusions and memory (rules own)
(deftemplate box-collision "The crude table's collision flag for a contact (logical)."
  (slot own (type SYMBOL)) (slot other (type SYMBOL)))

(deftemplate box-collision-sector "One row of the crude table: contacts bearing from..to (deg rel,
  clockwise) closer than factor x box-collision-range raise the flag."
  (slot from (type FLOAT)) (slot to (type FLOAT)) (slot factor (type FLOAT)))

(deftemplate box-turn "An edge box wants this heading (logical on the box fact)."
  (slot own (type SYMBOL)) (slot cell (type SYMBOL)) (slot heading (type FLOAT))
  (slot rule (type SYMBOL)) (slot why (type STRING) (default "")))

(deftemplate helo-task "What a helicopter is doing: its task (from commands) and the phase of it."
  (slot own (type SYMBOL))
  (slot task (type SYMBOL) (allowed-symbols box land hover launch) (default box))
  (slot phase (type SYMBOL) (allowed-symbols fly approach go-around descend deck station climb)
        (default fly))
  (slot on (type SYMBOL) (default nil))              ; the ship of a land/hover task
  (slot since (type FLOAT) (default 0.0)))

(deftemplate missile-turn "Heading rule: the short way to the target's bearing (logical)."
  (slot own (type SYMBOL)) (slot dir (type SYMBOL) (allowed-symbols right left))
  (slot delta (type FLOAT)))                         ; deg: bearing - heading mod 360

(deftemplate missile-pitch "Pitch rule: toward the target's elevation (logical)."
  (slot own (type SYMBOL)) (slot dir (type SYMBOL) (allowed-symbols up down))
  (slot delta (type FLOAT)))                         ; deg signed: elevation - pitch

;;; ---------------------------------------------------------------- orders out (air)
(deftemplate air-intent "A rule that wants to fly an air entity (logical); the highest level wins."
  (slot own (type SYMBOL))
  (slot level (type INTEGER))
  (slot rank (type FLOAT) (default 0.0))
  (slot heading (type FLOAT) (default -1.0))         ; deg true; -1 = keep
  (slot speed (type FLOAT) (default -1.0))           ; kt; -1 = keep
  (slot altitude (type FLOAT) (default -1.0))        ; yd; -1 = keep
  (slot pitch (type FLOAT) (default -999.0))         ; deg (missile); -999 = none
  (slot turn-rate (type FLOAT) (default -999.0))     ; deg/s (missile PN); -999 = none
  (slot pitch-rate (type FLOAT) (default -999.0))    ; deg/s (missile PN); -999 = none
  (slot mode (type SYMBOL) (allowed-symbols keep fly ride hover) (default keep))
  (slot on (type SYMBOL) (default nil))              ; ride/hover: the ship
  (multislot rules (type SYMBOL))
  (slot why (type STRING) (default "")))

(deftemplate air-order "At most one per air entity per cycle; Python reads and retracts it."
  (slot own (type SYMBOL)) (slot level (type INTEGER) (default 0))
  (slot heading (type FLOAT) (default -1.0)) (slot speed (type FLOAT) (default -1.0))
  (slot altitude (type FLOAT) (default -1.0)) (slot pitch (type FLOAT) (default -999.0))
  (slot turn-rate (type FLOAT) (default -999.0)) (slot pitch-rate (type FLOAT) (default -999.0))
  (slot mode (type SYMBOL) (default keep)) (slot on (type SYMBOL) (default nil))
  (multislot rules (type SYMBOL)) (slot why (type STRING) (default "")))

(deftemplate launch "Fire one SAM: Python creates it at the shooter's VLS and retracts this."
  (slot shooter (type SYMBOL)) (slot target (type SYMBOL))
  (multislot rules (type SYMBOL)) (slot why (type STRING) (default "")))

(deftemplate notice "Something for the event log (a refused command ...); Python reads and retracts."
  (slot entity (type SYMBOL)) (slot kind (type SYMBOL)) (slot why (type STRING) (default "")))

(deffunction ood-take-air "Every air-order, launch and notice as one flat list, retracted:
  air-order: A own level heading speed altitude pitch turn-rate pitch-rate mode on n rules... why;
  launch: L shooter target n rules... why; notice: N entity kind why."
  ()
  (bind ?out (create$))
  (do-for-all-facts ((?f air-order)) TRUE
    (bind ?out (create$ ?out A ?f:own ?f:level ?f:heading ?f:speed ?f:altitude ?f:pitch ?f:turn-rate
                        ?f:pitch-rate ?f:mode ?f:on (length$ ?f:rules) ?f:rules ?f:why))
    (retract ?f))
  (do-for-all-facts ((?f launch)) TRUE
    (bind ?out (create$ ?out L ?f:shooter ?f:target (length$ ?f:rules) ?f:rules ?f:why))
    (retract ?f))
  (do-for-all-facts ((?f notice)) TRUE
    (bind ?out (create$ ?out N ?f:entity ?f:kind ?f:why))
    (retract ?f))
  ?out)
