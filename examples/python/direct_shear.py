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

import matplotlib.pyplot as plt  # without a display, matplotlib draws to files only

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
    figure = args.out / "stress-and-cracks.png"
    draw(result.summary, result.history, figure)
    peak = result.summary["peak_strength_pa"] / 1e6
    print(f"peak {peak:.3f} MPa, {result.summary['cracks']['total']} cracks; figure: {figure}")


def draw(summary, h, figure):
    """Shear stress and cracks against displacement: up to the peak (where CI and CD are) and
    the whole test, with CI and CD as the stresses rockdem found."""
    chosen = (summary.get("thresholds") or {}).get("chosen") or {}
    d_mm = h["shear_displacement_m"] * 1e3
    at_peak = d_mm[h["shear_stress_pa"].argmax()]
    fig, panels = plt.subplots(1, 2, figsize=(12, 4.5))
    legend = []
    for ax, end, title in zip(panels, (3 * at_peak, d_mm[-1]), ("up to 3 × the peak's displacement", "the whole test")):
        keep = d_mm <= end
        cracks = ax.twinx()
        ax.plot(d_mm[keep], h["shear_stress_pa"][keep] / 1e6, color="black", label="shear stress")
        cracks.plot(d_mm[keep], h["cracks_tension"][keep], color="tab:blue", label="tension cracks")
        cracks.plot(d_mm[keep], h["cracks_shear"][keep], color="tab:red", label="shear cracks")
        for name, style in (("ci", ":"), ("cd", "--")):
            t = chosen.get(name)
            if t and t.get("stress") is not None:
                ax.axhline(t["stress"] / 1e6, color="grey", linestyle=style,
                           label=f"{name.upper()} {t['percent_of_peak']:.0f} % of peak")
        ax.set_xlabel("shear displacement (mm)")
        ax.set_ylabel("shear stress (MPa)")
        cracks.set_ylabel("cumulative cracks")
        ax.set_title(title)
        legend = [a + b for a, b in zip(ax.get_legend_handles_labels(), cracks.get_legend_handles_labels())]
    panels[0].legend(*legend, loc="center right", fontsize=8)
    sigma_n = summary["conditions"]["normal_stress_pa"] / 1e6
    peak = summary["peak_strength_pa"] / 1e6
    fig.suptitle(f"direct shear at σn = {sigma_n:.2f} MPa: peak {peak:.2f} MPa")
    fig.tight_layout()
    fig.savefig(figure, dpi=150)


if __name__ == "__main__":
    main()
