;;; wider_berth.clp -- give the lake's shore a wider berth: get-no-closer-than 2,500 yd.
;;;
;;; The built-in shore rules turn away when the shore ahead is nearer than the ship's
;;; get-no-closer-than distance, (gnct ?td) = max(?*gnct-min*, ?*gnct-factor* x tactical diameter)
;;; (templates.clp).  A user file loaded after the built-ins may redefine any tunable global;
;;; here the floor goes from 600 yd to 2,500 yd, so every ship turns at least 2,500 yd off.
;;;     oodsim run examples/lake_wider_berth/scenario.toml
;;; (The same file on another lake scenario: oodsim run lake --rules examples/lake_wider_berth/wider_berth.clp)

(defglobal ?*gnct-min* = 2500.0)   ; yd (built-in: 600; the cruiser's 2 x tactical diameter is ~1,500)
