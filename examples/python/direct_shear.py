"""The main direct shear from Python: run it, read its history, draw stress and cracks.

    pip install ./python matplotlib
    python examples/python/direct_shear.py                       # the main job, into out/python-direct-shear
    python examples/python/direct_shear.py TEST.toml --out DIR   # any direct shear test file

Writes DIR/stress-and-cracks.png: the shear stress and the cumulative crack count (tension and
shear) against the shear displacement, with the crack initiation and damage thresholds that
rockdem found on the count.
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only: no display needed
import matplotlib.pyplot as plt

import rockdem

HERE = Path(__file__).resolve().parent


def progress(update):
    """A one-line progress display."""
    if update["phase"] == "loading" and update.get("fraction") is not None:
        print(f"\r  loading {100 * update['fraction']:5.1f} %, {update['cracks']} cracks", end="", flush=True)
    elif update["phase"] == "genesis":
        print(f"genesis of {update['material']} …")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("test", nargs="?", default=HERE.parent / "direct-shear.toml", type=Path)
    parser.add_argument("--out", default=Path("out/python-direct-shear"), type=Path)
    args = parser.parse_args()

    result = rockdem.run(args.test, out=args.out, progress=progress)
    print()
    h = result.history
    d_mm = h["shear_displacement_m"] * 1e3

    fig, stress_axis = plt.subplots(figsize=(7, 4.5))
    stress_axis.plot(d_mm, h["shear_stress_pa"] / 1e6, color="black", label="shear stress")
    stress_axis.set_xlabel("shear displacement (mm)")
    stress_axis.set_ylabel("shear stress (MPa)")
    cracks_axis = stress_axis.twinx()
    cracks_axis.plot(d_mm, h["cracks_tension"], color="tab:blue", label="tension cracks")
    cracks_axis.plot(d_mm, h["cracks_shear"], color="tab:red", label="shear cracks")
    cracks_axis.set_ylabel("cumulative cracks")

    chosen = (result.summary.get("thresholds") or {}).get("chosen") or {}
    for name, style in (("ci", ":"), ("cd", "--")):
        t = chosen.get(name)
        if t and t.get("stress") is not None:
            stress_axis.axhline(t["stress"] / 1e6, color="grey", linestyle=style,
                                label=f"{name.upper()} {t['percent_of_peak']:.0f} % of peak")

    lines = stress_axis.get_legend_handles_labels()
    more = cracks_axis.get_legend_handles_labels()
    stress_axis.legend(lines[0] + more[0], lines[1] + more[1], loc="center right", fontsize=8)
    peak = result.summary["peak_strength_pa"] / 1e6
    sigma_n = result.summary["conditions"]["normal_stress_pa"] / 1e6
    stress_axis.set_title(f"direct shear at σn = {sigma_n:.2f} MPa: peak {peak:.2f} MPa")
    fig.tight_layout()
    figure = args.out / "stress-and-cracks.png"
    fig.savefig(figure, dpi=150)
    print(f"peak {peak:.3f} MPa, {result.summary['cracks']['total']} cracks; figure: {figure}")


if __name__ == "__main__":
    main()
