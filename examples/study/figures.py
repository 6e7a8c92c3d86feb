"""Figures of the study (PNG), from the same tables that are written as data."""

from __future__ import annotations

import numpy as np
import pandas as pd

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402

from .params import DT  # noqa: E402
from .report import range_text  # noqa: E402

COLORS = dict(Ms="tab:blue", a="tab:orange", alpha="tab:green", k="tab:red", c="tab:purple",
              sigma="tab:brown", d="tab:pink", k_exc="tab:olive", epsilon="tab:cyan",
              tau="tab:gray", dT="black")
FLOOR = 1e-6  # % (exact parameters give ~1e-7 %): the bottom of the log axes


def title(signal: str) -> str:
    """A signal's label with its frequency: the labels of parts run at 1 Hz only have none."""
    return signal if signal.endswith(" Hz") else f"1 Hz {signal}"


def mismatch(df: pd.DataFrame, path: str) -> None:
    """Per signal: max and RMS error against the relative offsets (with the Fig. 5(b) pair),
    and against dT (K) where it was swept."""
    signals = list(dict.fromkeys(df["signal"]))
    kinds = [("relative", "actuator parameter off by  [% of nominal]", 100.0)]
    if (df["param"] == DT).any():
        kinds.append(("dT", "actuator's temperature T_ref + dT:  dT  [K]", 1.0))
    fig, axes = plt.subplots(2 * len(kinds), len(signals),
                             figsize=(max(4.2 * len(signals), 8.4), 7.8 * len(kinds)),
                             constrained_layout=True, squeeze=False)
    for j, signal in enumerate(signals):
        g = df[df["signal"] == signal]
        for k, (kind, xlabel, scale) in enumerate(kinds):
            curves = g[g["param"] == DT] if kind == "dT" else g[~g["param"].isin((DT, "k+a"))]
            for i, (metric, label) in enumerate((("max_err", "max"), ("rms_err", "RMS"))):
                ax = axes[2 * k + i, j]
                for param, h in curves.groupby("param", sort=False):
                    h = h.sort_values("offset")
                    ax.plot(h["offset"] * scale, h[metric], lw=1.6, marker=".", ms=4,
                            color=COLORS.get(param), label=param)
                if kind == "relative":
                    pair = g[g["param"] == "k+a"]
                    ax.plot(pair["offset"] * 100, pair[metric], "kx", ms=8, mew=2,
                            label="k and a together (Fig. 5(b))")
                for thr in (1.0, 5.0):
                    ax.axhline(thr, color="0.5", lw=0.8, ls=":")
                ax.set_ylim(0, None)
                ax.grid(alpha=0.3)
                ax.set_xlabel(xlabel)
                if j == 0:
                    ax.set_ylabel(f"{label} tracking error  [% of amplitude]")
                ax.set_title(f"{title(signal)}: {label} error", fontsize=10)
    for k in range(len(kinds)):
        axes[2 * k, 0].legend(loc="upper center", fontsize=8.5)
    fig.suptitle("Mismatch curves: compensator at the nominal parameters, actuator with one "
                 "parameter off\n(the others nominal); dotted: 1 % and 5 %", fontsize=11)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def sobol(df: pd.DataFrame, ind: pd.DataFrame, q: pd.DataFrame, prob: dict, path: str) -> None:
    from .sobol import base_rows

    signals = list(dict.fromkeys(ind["signal"]))
    fig, axes = plt.subplots(len(signals), 2, figsize=(12, 4.3 * len(signals)),
                             constrained_layout=True, squeeze=False)
    names = prob["names"]
    bounds = ", ".join(range_text(n, lo, hi) for n, (lo, hi) in zip(names, prob["bounds"]))
    for i, signal in enumerate(signals):
        s = ind[ind["signal"] == signal].set_index("param").loc[names]
        ax = axes[i, 0]
        x = np.arange(len(names))
        ax.bar(x - 0.18, s["S1"], 0.36, yerr=s["S1_conf"], capsize=4, label="first order S1")
        ax.bar(x + 0.18, s["ST"], 0.36, yerr=s["ST_conf"], capsize=4, label="total ST")
        ax.set_xticks(x, names)
        ax.set_ylim(min(-0.05, float((s["S1"] - s["S1_conf"]).min()) - 0.02), 1.05)
        ax.axhline(0, color="black", lw=0.8)
        ax.set_ylabel("Sobol index of the RMS error")
        ax.set_title(f"{title(signal)}: indices with 95 % intervals",
                     fontsize=10)
        ax.legend(fontsize=9)
        ax.grid(alpha=0.3, axis="y")
        g = df[df["signal"] == signal]
        base = g.iloc[base_rows(len(g), len(names))]
        ax = axes[i, 1]
        for metric, color, label in (("rms_err", "tab:blue", "RMS"), ("max_err", "tab:red", "max")):
            y = base[metric].to_numpy()
            q95 = float(q[(q["signal"] == signal) & (q["metric"] == metric)]["q95"].iloc[0])
            ax.hist(y, bins=60, color=color, alpha=0.5, label=f"{label} error")
            ax.axvline(q95, color=color, lw=1.6, ls="--", label=f"95 % of {label} < {q95:.2f} %")
        ax.set_xlabel("tracking error  [% of amplitude]")
        ax.set_ylabel("simulations")
        ax.set_title(f"error distribution over {len(base)} uniform parameter sets", fontsize=10)
        ax.legend(fontsize=9)
        ax.grid(alpha=0.3)
    fig.suptitle(f"Global sensitivity: actuator parameters uniform within {bounds}, "
                 "compensator nominal", fontsize=11)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def envelope(df: pd.DataFrame, cfg, path: str) -> None:
    waves = list(dict.fromkeys(df["signal"]))
    fig, axes = plt.subplots(1, len(waves), figsize=(6.5 * len(waves), 5.4),
                             constrained_layout=True, squeeze=False)
    for ax, wave in zip(axes[0], waves):
        g = df[df["signal"] == wave]
        grid = g.pivot(index="amp_ms", columns="freq", values="max_err").sort_index()
        F, A = np.meshgrid(grid.columns.to_numpy(), grid.index.to_numpy())
        Z = np.maximum(grid.to_numpy(), FLOOR)
        pcm = ax.pcolormesh(F, A, Z, shading="nearest", norm=LogNorm(vmin=1e-3, vmax=1e2),
                            cmap="viridis")
        if Z.min() < cfg.threshold < Z.max():
            cs = ax.contour(F, A, np.log10(Z), levels=[np.log10(cfg.threshold)], colors="white",
                            linewidths=2.2)
            ax.clabel(cs, fmt=lambda _: f"{cfg.threshold:g} %", fontsize=9)
        ax.set_xscale("log")
        ax.set_xlabel("frequency of u_d  [Hz]")
        ax.set_ylabel("amplitude of u_d  [fraction of Ms]")
        ax.set_title(f"{wave}: max tracking error; white: {cfg.threshold:g} % contour", fontsize=10)
        fig.colorbar(pcm, ax=ax, label="max tracking error  [% of amplitude]")
    fig.suptitle(f"Operating envelope: exact actuator behind an amplifier with |H| <= "
                 f"{cfg.amp_limit:g} A/m and |dH/dt| <= {cfg.amp_slew:g} A/m/s (paper Fig. 6)",
                 fontsize=11)
    fig.savefig(path, dpi=130)
    plt.close(fig)
