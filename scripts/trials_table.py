#!/usr/bin/env python3
"""Print the Markdown table of every class's trials against the IMO MSC.137(76) limits (docs/ship_classes.md)."""

from oodsim.shipclass import SHIP_CLASSES, load_class
from oodsim.trials import imo, manoeuvres


def main():
    print("| class | L (yd) | test speed (kt) | L/V (s) | advance (L) | tactical dia. (yd / L) | "
          "10/10 1st / 2nd overshoot (deg) [limit] | 20/20 1st (deg) [25] | initial turning (L) [2.5] | "
          "stop track reach (yd / L) [15 L] | time to stop (s) | steady rate (deg/s) | speed loss (kt) | max roll (deg) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name in SHIP_CLASSES:
        c = load_class(name)
        v = imo.test_speed_kts(c)
        lv = imo.l_over_v(c, v)
        t, _ = manoeuvres.turn(c, v, c.rudder_hard_over_deg, 5.0)
        z10, _ = manoeuvres.zigzag(c, v, 10.0, 5.0)
        z20, _ = manoeuvres.zigzag(c, v, 20.0, 5.0)
        s, _ = manoeuvres.stop(c, v, 5.0)
        print(f"| {name} | {c.length_yd:.0f} | {v:.1f} | {lv:.1f} | {t['advance_L']:.2f} [4.5] | "
              f"{t['tactical_diameter_yd']:.0f} / {t['tactical_diameter_L']:.2f} [5] | "
              f"{z10['first_overshoot_deg']:.1f} / {z10['second_overshoot_deg']:.1f} "
              f"[{imo.zigzag10_first_limit(lv):.1f} / {imo.zigzag10_second_limit(lv):.1f}] | "
              f"{z20['first_overshoot_deg']:.1f} | {z10['initial_turning_distance_L']:.2f} | "
              f"{s['track_reach_yd']:.0f} / {s['track_reach_L']:.1f} | {s['time_to_stop_s']:.0f} | "
              f"{t['steady_turn_rate_dps']:.2f} | {t['speed_loss_kts']:.1f} | {t['max_roll_deg']:.1f} |")


if __name__ == "__main__":
    main()
