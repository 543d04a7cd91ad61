;;; helo.clp -- the helicopter's control rules (seed thesis ch. VI E): box flying, land on a ship,
;;; hover over a ship, launch.
;;;
;;; A `helo-task` remembers what the helicopter is doing (box | land | hover | launch) and the phase
;;; of it; user commands (`command` facts: land/hover on a ship, launch) change it.  Each phase asserts
;;; one air-intent at ?*air* (box flying at ?*zone*).  Landing, as the seed: steer at the ship at
;;; helo-speed-factor (3) times her speed; over the deck with the heading matched -> descend matching
;;; her course and speed, then ride the deck (ride mode: stays on deck while she turns); over the deck
;;; with the wrong heading -> go around to a point astern and approach again.  Hover: the same
;;; approach, then hold station helo-hover-height above her deck.  Launch: climb and accelerate to
;;; preset values, then fly the box rules.  Python precomputes the `deck` geometry, including the
;;; closing velocity (intercept-heading/-speed) for helo-speed-factor.

(deffunction helo-station-speed "kt: the ship's speed, corrected to close the along-deck offset ?fwd."
  (?ship-speed ?fwd)
  (max 0.0 (- ?ship-speed (/ (/ ?fwd ?*helo-station-time*) ?*kt-yds*))))

(deffunction helo-station-heading "deg: the ship's heading, corrected toward the centreline (?stbd yd off)."
  (?ship-heading ?stbd)
  (norm360 (- ?ship-heading (max (- 0 ?*helo-lateral-max*) (min ?*helo-lateral-max* (* ?stbd ?*helo-lateral-gain*))))))

;;; ---------------------------------------------------------------- tasks from commands
(defrule helo-task-start-flag
  "A helicopter without a task flies the box rules."
  (declare (salience ?*assess*))
  (helo (id ?h))
  (not (helo-task (own ?h)))
  =>
  (assert (helo-task (own ?h) (task box) (phase fly) (since ?*now*))))

(defrule helo-command-default-ship
  "land/hover without a ship: the nearest ship of a class whose file names that order (class-default:
   the carrier for land, the cruiser for hover in the built-in classes)."
  (declare (salience (+ ?*assess* 10)))
  ?c <- (command (entity ?h) (order ?o&land|hover) (on nil))
  (class-default (order ?o) (class ?k))
  (deck (helo ?h) (ship ?s) (class ?k) (range ?r))
  (not (deck (helo ?h) (class ?k) (range ?r2&:(< ?r2 ?r))))
  =>
  (modify ?c (on ?s)))

(defrule helo-command-land-accept
  "Command land or hover on a ship that has a deck: approach her."
  (declare (salience ?*assess*))
  ?c <- (command (entity ?h) (order ?o&land|hover) (on ?s&~nil))
  ?t <- (helo-task (own ?h))
  (deck (helo ?h) (ship ?s))
  =>
  (retract ?c)
  (modify ?t (task ?o) (phase approach) (on ?s) (since ?*now*)))

(defrule helo-command-launch-accept
  "Command launch: climb and accelerate (off the deck if she is on one)."
  (declare (salience ?*assess*))
  ?c <- (command (entity ?h) (order launch))
  ?t <- (helo-task (own ?h))
  =>
  (retract ?c)
  (modify ?t (task launch) (phase climb) (since ?*now*)))

(defrule helo-command-refuse
  "A helicopter command no rule could take (no such ship, or no helicopter of that name)."
  (declare (salience (- ?*assess* 10)))
  ?c <- (command (entity ?h) (order ?o&land|hover|launch) (on ?s))
  =>
  (retract ?c)
  (assert (notice (entity ?h) (kind refused)
                  (why (format nil "helo: cannot %s on %s (no such helicopter or deck)" ?o ?s)))))

;;; ---------------------------------------------------------------- approach, go around
(defrule helo-approach-aligned-accept
  "Over the deck with the heading matched: land -> descend, hover -> hold station."
  (declare (salience ?*assess*))
  ?t <- (helo-task (own ?h) (task ?k&land|hover) (phase approach) (on ?s))
  (deck (helo ?h) (ship ?s) (over yes) (heading-error ?e&:(<= (abs ?e) ?*helo-align*)))
  =>
  (modify ?t (phase (if (eq ?k land) then descend else station)) (since ?*now*)))

(defrule helo-approach-misaligned-go-around
  "Over the deck with the wrong heading: go around and approach again from astern."
  (declare (salience ?*assess*))
  ?t <- (helo-task (own ?h) (task land|hover) (phase approach) (on ?s))
  (deck (helo ?h) (ship ?s) (over yes) (heading-error ?e&:(> (abs ?e) ?*helo-align*)))
  =>
  (modify ?t (phase go-around) (since ?*now*)))

(defrule helo-go-around-reached-approach
  "Approach point astern reached: approach the deck again."
  (declare (salience ?*assess*))
  ?t <- (helo-task (own ?h) (phase go-around) (on ?s))
  (deck (helo ?h) (ship ?s) (astern-range ?r&:(< ?r ?*helo-astern-capture*)))
  =>
  (modify ?t (phase approach) (since ?*now*)))

(defrule helo-station-deck-lost-approach
  "Descending or hovering but no longer over the deck: approach again."
  (declare (salience ?*assess*))
  ?t <- (helo-task (own ?h) (phase descend|station) (on ?s))
  (deck (helo ?h) (ship ?s) (over no))
  =>
  (modify ?t (phase approach) (since ?*now*)))

(defrule helo-approach-steer
  "Approach: close on the deck's aim point at 3 x her speed (her velocity plus a closing speed that
   shrinks with the range, so the helicopter arrives over the deck flying with her)."
  (declare (salience ?*air*))
  (logical (helo-task (own ?h) (task ?k) (phase approach) (on ?s))
           (deck (helo ?h) (ship ?s) (over no) (bearing ?b) (range ?r) (z ?dz)
                 (intercept-heading ?ih) (intercept-speed ?is)))
  =>
  (assert (air-intent (own ?h) (level ?*air*) (heading ?ih) (speed ?is)
                      (altitude (+ ?dz ?*helo-approach-height*)) (mode fly)
                      (rules helo-command-land-accept helo-approach-steer)
                      (why (format nil "helo %s: %s bears %s, %s yd → steer %s at %s kt" ?k ?s (fmt-deg ?b)
                                   (fmt-yd ?r) (fmt-deg ?ih) (fmt-kt ?is))))))

(defrule helo-go-around-steer
  "Go around: fly to the approach point astern of the ship."
  (declare (salience ?*air*))
  (logical (helo-task (own ?h) (task ?k) (phase go-around) (on ?s))
           (deck (helo ?h) (ship ?s) (astern-bearing ?b) (astern-range ?r) (z ?dz) (ship-speed ?ss)))
  =>
  (bind ?spd (max ?*helo-goaround-speed* (* ?*helo-speed-factor* ?ss)))
  (assert (air-intent (own ?h) (level ?*air*) (heading ?b) (speed ?spd)
                      (altitude (+ ?dz ?*helo-approach-height*)) (mode fly)
                      (rules helo-approach-misaligned-go-around helo-go-around-steer)
                      (why (format nil "helo %s: heading not matched over %s → go around, point astern bears %s, %s yd"
                                   ?k ?s (fmt-deg ?b) (fmt-yd ?r))))))

;;; ---------------------------------------------------------------- over the deck
(defrule helo-descend-steer
  "Over the deck, heading matched: match her course and speed and descend to the deck."
  (declare (salience ?*air*))
  (logical (helo-task (own ?h) (task land) (phase descend) (on ?s))
           (deck (helo ?h) (ship ?s) (over yes) (fwd ?f) (stbd ?st) (z ?dz) (ship-heading ?sh) (ship-speed ?ss)))
  =>
  (assert (air-intent (own ?h) (level ?*air*) (heading (helo-station-heading ?sh ?st))
                      (speed (helo-station-speed ?ss ?f)) (altitude ?dz) (mode fly)
                      (rules helo-approach-aligned-accept helo-descend-steer)
                      (why (format nil "helo land: over %s, heading matched → descend, course %s at %s kt"
                                   ?s (fmt-deg ?sh) (fmt-kt ?ss))))))

(defrule helo-descend-touchdown
  "Down on the deck: ride it."
  (declare (salience ?*assess*))
  ?t <- (helo-task (own ?h) (task land) (phase descend) (on ?s))
  (helo (id ?h) (z ?z))
  (deck (helo ?h) (ship ?s) (over yes) (z ?dz&:(<= (- ?z ?dz) ?*helo-touchdown*)))
  =>
  (modify ?t (phase deck) (since ?*now*)))

(defrule helo-deck-ride
  "On deck: stay there matching her course and speed (ride mode), also while she turns."
  (declare (salience ?*air*))
  (logical (helo-task (own ?h) (task land) (phase deck) (on ?s)))
  =>
  (assert (air-intent (own ?h) (level ?*air*) (mode ride) (on ?s)
                      (rules helo-descend-touchdown helo-deck-ride)
                      (why (format nil "helo: on deck of %s → ride with her" ?s)))))

(defrule helo-hover-station-steer
  "Hover over the ship: match her course and speed helo-hover-height above her deck."
  (declare (salience ?*air*))
  (logical (helo-task (own ?h) (task hover) (phase station) (on ?s))
           (deck (helo ?h) (ship ?s) (over yes) (fwd ?f) (stbd ?st) (z ?dz) (ship-heading ?sh) (ship-speed ?ss)))
  =>
  (assert (air-intent (own ?h) (level ?*air*) (heading (helo-station-heading ?sh ?st))
                      (speed (helo-station-speed ?ss ?f)) (altitude (+ ?dz ?*helo-hover-height*)) (mode hover)
                      (on ?s) (rules helo-approach-aligned-accept helo-hover-station-steer)
                      (why (format nil "helo hover: over %s → hold station, course %s at %s kt"
                                   ?s (fmt-deg ?sh) (fmt-kt ?ss))))))

;;; ---------------------------------------------------------------- launch, then the box
(defrule helo-launch-climb
  "Launch: climb to helo-launch-altitude and accelerate to helo-launch-speed on the present heading."
  (declare (salience ?*air*))
  (logical (helo-task (own ?h) (task launch) (phase climb)))
  =>
  (assert (air-intent (own ?h) (level ?*air*) (speed ?*helo-launch-speed*) (altitude ?*helo-launch-altitude*)
                      (mode fly) (rules helo-command-launch-accept helo-launch-climb)
                      (why (format nil "helo launch: climb to %s yd at %s kt" (fmt-yd ?*helo-launch-altitude*)
                                   (fmt-kt ?*helo-launch-speed*))))))

(defrule helo-launch-reached-box
  "Preset altitude and speed reached: back to the box rules."
  (declare (salience ?*assess*))
  ?t <- (helo-task (own ?h) (task launch) (phase climb))
  (helo (id ?h) (z ?z&:(>= ?z (- ?*helo-launch-altitude* ?*helo-launch-tolerance*)))
        (speed ?v&:(>= ?v (- ?*helo-launch-speed* ?*helo-launch-tolerance*))))
  =>
  (modify ?t (task box) (phase fly) (on nil) (since ?*now*)))

(defrule helo-box-steer
  "Flying the box rules: take the edge box's left turn."
  (declare (salience ?*zone*))
  (logical (helo-task (own ?h) (task box))
           (box-turn (own ?h) (heading ?hd) (rule ?r) (why ?w))
           (helo (id ?h)))
  =>
  (assert (air-intent (own ?h) (level ?*zone*) (heading ?hd) (mode fly) (rules ?r helo-box-steer) (why ?w))))
