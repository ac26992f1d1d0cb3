#!/usr/bin/python3
"""sphlab's probes and gauges against the experiments: Lobovsky et al. (2014), H = 300 mm, and
SPHERIC benchmark 2 (Kleefsman et al. 2005).

Usage: validation_report.py lobovsky STUDY_OUTPUT DOCS_VALIDATION
       validation_report.py spheric2 STUDY_OUTPUT DOCS_VALIDATION
       validation_report.py martin_moyce STUDY_OUTPUT DOCS_VALIDATION

lobovsky: reads STUDY_OUTPUT/results.json (sphlab study studies/validation_lobovsky.json) and each run's
pressure_probes.csv and wave_gauges.csv, and the experiment in data/lobovsky2014/. Writes to
DOCS_VALIDATION: lobovsky_sensor{1..4}.png (our pressure over the experiment's, one figure per
sensor, every run), lobovsky_gauges.png (H1-H4), lobovsky_pareto.png (sensor-2 RMS error
against wall time) and lobovsky.md (the table below, printed too).

Dimensionless as the data: t* = t sqrt(g / H), p* = p / (rho0 g H), h* = h / H. Definitions:
  arrival  first t* where p* > 0.1;
  peak     max p* within 0.5 of arrival (the first impact);
  plateau  mean p* over t* in [4, 5] (after the impact, before the reflected wave returns);
  RMS      of p*(ours) - p*(experiment) over the experiment's samples in t* [2.3, 7.1];
  filtered peak: the first peak of the signal after a running median over 2 ms (10 of our
           samples), which removes isolated acoustic spikes (reported beside the raw peak,
           not instead of it; the experiment's peak is raw);
  >50 Hz   fraction of the signal's energy (variance) above 50 Hz over t* [2.3, 7.1].
Sensor 2's experiment is the pointwise median of the repetitions (band: the 2.5 and 97.5 %
curves; the peak band is the maxima of those curves); sensors 1, 3, 4 are the single event 5.
Gauges: RMS of h*(ours) - h*(experiment) over the experiment's samples up to t* = 11, and up
to t* = 5 (before the reflected wave breaks over the gauges) (ETSIN 01 filling; H2-H4 have a
second filling, ETSIN 02, also drawn).

spheric2: the same for studies/validation_spheric2.json against
data/spheric_test2_kleefsman2005/test_case_2_exp_data.dat, in SI units: spheric2_P{1..8}.png,
spheric2_gauges.png, spheric2.md. P1 impact: first t where P1 > 1000 Pa; peak: max over
t in [0.3, 0.7] s; gauges: RMS height error over 0-6 s over the initial column height 0.55 m;
>50 Hz as above over t in [0.3, 6] s.

martin_moyce: studies/validation_martin_moyce.json against data/dambreak_2d/ (Martin & Moyce
1952, n^2 = 2): martin_moyce.png and martin_moyce.md. Front: Z = x/a against T = t sqrt(2g/a),
error at T = 1, 2, 3 and RMS over the experiment's points with 0.5 <= T <= 3 (before the front
reaches the far wall at Z = 4); column height: eta = h/(2a) against tau = t sqrt(g/a), RMS over
the experiment's points.
"""
import json
import os
import sys

if __name__ == "__main__" and any(a in ("-h", "--help") for a in sys.argv[1:]):
    sys.exit(print(__doc__))  # before matplotlib, so help works without it

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

H, G, RHO0 = 0.3, 9.81, 1000.0
T_SCALE = np.sqrt(G / H)  # t* = t T_SCALE
P_SCALE = RHO0 * G * H
DATA = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "lobovsky2014")
# Event-5 files by sensor (the header line of each file names its sensor).
SENSOR_FILES = {1: "Fig18_peak_event_5_sensors_5.dat", 2: "Fig18_peak_event_5_sensors_4.dat",
                3: "Fig18_peak_event_5_sensors_2.dat", 4: "Fig18_peak_event_5_sensors_1.dat"}
GAUGE_FILES = {"H1": ["Fig16_WaterLevels_H1_2.dat"],
               "H2": ["Fig16_WaterLevels_H2_4.dat", "Fig16_WaterLevels_H2_3.dat"],
               "H3": ["Fig16_WaterLevels_H3_4.dat", "Fig16_WaterLevels_H3_3.dat"],
               "H4": ["Fig16_WaterLevels_H4_5.dat", "Fig16_WaterLevels_H4_4.dat"]}
EVENT = (2.3, 7.1)


def read_csv(path):
    with open(path) as f:
        header = [h.split(" [")[0] for h in f.readline().strip().split(",")]  # "t [s]" is column "t"
    values = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {name: values[:, k] for k, name in enumerate(header)}


def experiment_sensor(sensor):
    """(t*, p*, band) of a sensor; band = (p2.5, p97.5) for sensor 2, else None."""
    if sensor == 2:
        d = np.loadtxt(os.path.join(DATA, "Fig31_Wemmenhove_sensor2_compared_graph.csv"), delimiter=",",
                       skiprows=1)
        return d[:, 0], d[:, 2], (d[:, 1], d[:, 3])
    d = np.loadtxt(os.path.join(DATA, SENSOR_FILES[sensor]))
    return d[:, 0], d[:, 1], None


def arrival(t, p):
    above = np.nonzero(p > 0.1)[0]
    return t[above[0]] if len(above) else float("nan")


def first_peak(t, p):
    start = arrival(t, p)
    window = (t >= start) & (t <= start + 0.5)
    return p[window].max() if window.any() else float("nan")


def running_median(t_star, p, seconds=2e-3):
    """Running median of p over `seconds` of physical time (centred)."""
    dt = np.median(np.diff(t_star)) / T_SCALE
    half = max(1, int(round(seconds / dt / 2)))
    padded = np.pad(p, half, mode="edge")
    windows = np.lib.stride_tricks.sliding_window_view(padded, 2 * half + 1)
    return np.median(windows, axis=1)[: len(p)]


def plateau(t, p):
    window = (t >= 4) & (t <= 5)
    return p[window].mean() if window.any() else float("nan")


def variance_share_above(t, p, cutoff_hz=50.0):
    """Share of the variance of p(t) (t in seconds) above cutoff_hz, on a uniform grid."""
    if len(t) < 16:
        return float("nan")
    grid = np.arange(t[0], t[-1], np.median(np.diff(t)))
    signal = np.interp(grid, t, p)
    signal = signal - signal.mean()
    power = np.abs(np.fft.rfft(signal)) ** 2
    frequency = np.fft.rfftfreq(len(signal), grid[1] - grid[0])
    total = power[1:].sum()
    return power[frequency > cutoff_hz].sum() / total if total > 0 else float("nan")


def high_frequency_fraction(t_star, p, cutoff_hz=50.0):
    """variance_share_above over the event window, for a series in t*."""
    window = (t_star >= EVENT[0]) & (t_star <= EVENT[1])
    return variance_share_above(t_star[window] / T_SCALE, p[window], cutoff_hz)


def rms_against(t_ref, p_ref, t, p, window):
    inside = (t_ref >= window[0]) & (t_ref <= min(window[1], t[-1]))
    return float(np.sqrt(np.mean((np.interp(t_ref[inside], t, p) - p_ref[inside]) ** 2)))


def load_runs(study):
    results = json.load(open(os.path.join(study, "results.json")))
    runs = []
    for run in results["runs"]:
        folder = os.path.join(study, run["folder"])
        probes = read_csv(os.path.join(folder, "pressure_probes.csv"))
        gauges = read_csv(os.path.join(folder, "wave_gauges.csv"))
        runs.append({"label": " / ".join(run["labels"]), "metrics": run["metrics"], "probes": probes,
                     "gauges": gauges})
    return runs


def sensor_rows(runs):
    rows = []
    for sensor in range(1, 5):
        t_exp, p_exp, band = experiment_sensor(sensor)
        exp = {"arrival": arrival(t_exp, p_exp), "peak": first_peak(t_exp, p_exp), "plateau": plateau(t_exp, p_exp),
               "hf": high_frequency_fraction(t_exp, p_exp)}
        peak_band = (band[0].max(), band[1].max()) if band else None
        rows.append(("experiment", sensor, exp, None, None, peak_band))
        for run in runs:
            t = run["probes"]["t"] * T_SCALE
            p = run["probes"]["sensor%d_Pa" % sensor] / P_SCALE
            ours = {"arrival": arrival(t, p), "peak": first_peak(t, p), "plateau": plateau(t, p),
                    "hf": high_frequency_fraction(t, p), "filtered": first_peak(t, running_median(t, p))}
            rms = rms_against(t_exp, p_exp, t, p, EVENT)
            rows.append((run["label"], sensor, ours, exp, rms, peak_band))
    return rows


def gauge_rows(runs):
    rows = []
    for run in runs:
        errors = {}
        for name, files in GAUGE_FILES.items():
            d = np.loadtxt(os.path.join(DATA, files[0]))
            t = run["gauges"]["t"] * T_SCALE
            h = run["gauges"][name + "_m"] / H
            errors[name] = rms_against(d[:, 0], d[:, 1], t, h, (0.0, 11.0))
            errors[name + "_early"] = rms_against(d[:, 0], d[:, 1], t, h, (0.0, 5.0))
        rows.append((run["label"], errors, run["metrics"]))
    return rows


def percent(ours, reference):
    return "%+.1f %%" % (100 * (ours - reference) / reference) if np.isfinite(ours) else "-"


def table(runs):
    lines = ["| run | sensor | arrival t* | error | first peak p* | error | filtered peak p* | plateau p* | error | "
             "RMS p* | energy > 50 Hz |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for label, sensor, values, exp, rms, band in sensor_rows(runs):
        if exp is None:
            peak = "%.3f" % values["peak"] + (" (band %.2f-%.2f)" % band if band else "")
            lines.append("| **experiment** | %d | %.3f | | %s | | | %.3f | | | %.3f |"
                         % (sensor, values["arrival"], peak, values["plateau"], values["hf"]))
            continue
        inside = ""
        if band:
            inside = " in band" if band[0] <= values["peak"] <= band[1] else " outside band"
        filtered_inside = ""
        if band:
            filtered_inside = " in band" if band[0] <= values["filtered"] <= band[1] else " outside band"
        lines.append("| %s | %d | %.3f | %s | %.3f | %s%s | %.3f (%s%s) | %.3f | %s | %.3f | %.3f |"
                     % (label, sensor, values["arrival"], percent(values["arrival"], exp["arrival"]), values["peak"],
                        percent(values["peak"], exp["peak"]), inside, values["filtered"],
                        percent(values["filtered"], exp["peak"]), filtered_inside, values["plateau"],
                        percent(values["plateau"], exp["plateau"]), rms, values["hf"]))
    lines += ["", "| run | H1 RMS h* to t* 11 (to 5) | H2 | H3 | H4 | wall time [s] | particle-steps/s | verdict |",
              "|---|---|---|---|---|---|---|---|"]
    for label, errors, metrics in gauge_rows(runs):
        cells = ["%.3f (%.3f)" % (errors[name], errors[name + "_early"]) for name in ("H1", "H2", "H3", "H4")]
        lines.append("| %s | %s | %.0f | %.2e | %s |"
                     % (label, " | ".join(cells), metrics["wall_time"], metrics["particle_steps_per_s"],
                        metrics["verdict"]))
    return "\n".join(lines) + "\n"


def plot_sensors(runs, out):
    """One figure per sensor, one panel per treatment (its resolutions overlaid) over the experiment."""
    treatments = []
    for run in runs:
        treatment = run["label"].split(" / ")[0]
        if treatment not in treatments:
            treatments.append(treatment)
    colours = plt.cm.tab10(np.linspace(0, 1, 10))
    for sensor in range(1, 5):
        t_exp, p_exp, band = experiment_sensor(sensor)
        top = 3 * (band[1].max() if band else p_exp.max())
        fig, axes = plt.subplots(len(treatments), 1, figsize=(8, 2.6 * len(treatments)), sharex=True, squeeze=False)
        for ax, treatment in zip(axes[:, 0], treatments):
            if band:
                ax.fill_between(t_exp, band[0], band[1], color="0.8", label="experiment 2.5-97.5 %")
            ax.plot(t_exp, p_exp, color="k", lw=1.0, label="experiment" + (" (median)" if band else " (event 5)"))
            shown = [run for run in runs if run["label"].split(" / ")[0] == treatment]
            for k, run in enumerate(shown):
                ax.plot(run["probes"]["t"] * T_SCALE, run["probes"]["sensor%d_Pa" % sensor] / P_SCALE,
                        color=colours[k % 10], lw=0.7, alpha=0.8, label=run["label"])
            ax.set_xlim(1.5, 7.2)
            ax.set_ylim(-0.5, top)
            ax.set_ylabel("p / (rho g H)")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7, loc="upper right")
        axes[-1, 0].set_xlabel("t* = t sqrt(g/H)")
        axes[0, 0].set_title("Lobovsky et al. 2014, H = 300 mm: sensor %d (axis cut at %.1f, 3x the experiment's "
                             "peak)" % (sensor, top), fontsize=10)
        fig.tight_layout()
        fig.savefig(os.path.join(out, "lobovsky_sensor%d.png" % sensor), dpi=120)
        plt.close(fig)


def save_gauge_figure(fig, axes, xlabel, path):
    """Grid, x labels on the bottom row, legend in the first panel, written to path."""
    for ax in axes.flat:
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel(xlabel)
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_gauges(runs, out):
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    colours = plt.cm.tab10(np.linspace(0, 1, 10))
    for ax, (name, files) in zip(axes.flat, GAUGE_FILES.items()):
        for k, file in enumerate(files):
            d = np.loadtxt(os.path.join(DATA, file))
            ax.plot(d[:, 0], d[:, 1], color="k", ls="-" if k == 0 else "--", lw=1.0,
                    label="experiment" + (" (ETSIN 0%d)" % (k + 1) if len(files) > 1 else ""))
        for k, run in enumerate(runs):
            ax.plot(run["gauges"]["t"] * T_SCALE, run["gauges"][name + "_m"] / H, color=colours[k % 10], lw=0.9,
                    label=run["label"])
        ax.set_title(name)
        ax.set_ylabel("h / H")
    save_gauge_figure(fig, axes, "t* = t sqrt(g/H)", os.path.join(out, "lobovsky_gauges.png"))


def plot_error_against_cost(runs, errors, ylabel, title, path):
    """Each run's error against its wall time, labelled: the speed-against-error plot."""
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    for run, error in zip(runs, errors):
        ax.plot(run["metrics"]["wall_time"], error, "o")
        ax.annotate(run["label"], (run["metrics"]["wall_time"], error), fontsize=7)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wall time [s] (2 threads)")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_pareto(runs, out):
    t_exp, p_exp, _ = experiment_sensor(2)
    errors = [rms_against(t_exp, p_exp, run["probes"]["t"] * T_SCALE, run["probes"]["sensor2_Pa"] / P_SCALE, EVENT)
              for run in runs]
    plot_error_against_cost(runs, errors, "sensor 2: RMS of p* - median over t* 2.3-7.1",
                            "Lobovsky 2014: error against cost", os.path.join(out, "lobovsky_pareto.png"))


SPHERIC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "spheric_test2_kleefsman2005",
                       "test_case_2_exp_data.dat")
SPHERIC_COLUMN_HEIGHT = 0.55


def spheric_experiment():
    # The height columns are in the order H3, H2, H1, H4 (data/spheric_test2_kleefsman2005/PROVENANCE.md).
    names = ["t"] + ["P%d" % k for k in range(1, 9)] + ["H3", "H2", "H1", "H4"]
    d = np.loadtxt(SPHERIC, skiprows=1)
    return {name: d[:, k] for k, name in enumerate(names)}


def spheric_impact(t, p):
    above = np.nonzero(p > 1000.0)[0]
    return t[above[0]] if len(above) else float("nan")


def spheric_peak(t, p):
    window = (t >= 0.3) & (t <= 0.7)
    return p[window].max() if window.any() else float("nan")


def spheric_hf(t, p):
    window = (t >= 0.3) & (t <= 6.0)
    return variance_share_above(t[window], p[window])


def spheric_report(study, out):
    exp = spheric_experiment()
    runs = load_runs(study)
    lines = ["| run | P1 impact t [s] | error | P1 peak [Pa] | error | P3 peak [Pa] | error | P1 energy > 50 Hz | "
             "H2 RMS / 0.55 m | H4 RMS / 0.55 m | lost particles | wall time [s] | verdict |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    lines.append("| **experiment** | %.3f | | %.0f | | %.0f | | %.3f | | | | | |"
                 % (spheric_impact(exp["t"], exp["P1"]), spheric_peak(exp["t"], exp["P1"]),
                    spheric_peak(exp["t"], exp["P3"]), spheric_hf(exp["t"], exp["P1"])))
    for run in runs:
        t, probes, gauges = run["probes"]["t"], run["probes"], run["gauges"]
        rms = {}
        for name in ("H2", "H4"):
            rms[name] = rms_against(exp["t"], exp[name], gauges["t"], gauges[name + "_m"], (0.0, 6.0))
        impact = spheric_impact(t, probes["P1_Pa"])
        lines.append("| %s | %.3f | %s | %.0f | %s | %.0f | %s | %.3f | %.3f | %.3f | %s | %.0f | %s |" % (
            run["label"], impact, percent(impact, spheric_impact(exp["t"], exp["P1"])),
            spheric_peak(t, probes["P1_Pa"]), percent(spheric_peak(t, probes["P1_Pa"]), spheric_peak(exp["t"], exp["P1"])),
            spheric_peak(t, probes["P3_Pa"]), percent(spheric_peak(t, probes["P3_Pa"]), spheric_peak(exp["t"], exp["P3"])),
            spheric_hf(t, probes["P1_Pa"]), rms["H2"] / SPHERIC_COLUMN_HEIGHT, rms["H4"] / SPHERIC_COLUMN_HEIGHT,
            run["metrics"]["escaped_particles"], run["metrics"]["wall_time"], run["metrics"]["verdict"]))
    text = "\n".join(lines) + "\n"
    with open(os.path.join(out, "spheric2.md"), "w") as f:
        f.write(text)
    print(text)
    colours = plt.cm.tab10(np.linspace(0, 1, 10))
    for k in range(1, 9):
        fig, ax = plt.subplots(figsize=(8, 4.5))
        ax.plot(exp["t"], exp["P%d" % k], color="k", lw=0.8, label="experiment")
        for c, run in enumerate(runs):
            ax.plot(run["probes"]["t"], run["probes"]["P%d_Pa" % k], color=colours[c % 10], lw=0.9, label=run["label"])
        ax.set_xlim(0, 6)
        top = 3 * max(exp["P%d" % k].max(), 1000.0)
        ax.set_ylim(-0.1 * top, top)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("p [Pa]")
        ax.set_title("SPHERIC benchmark 2 (Kleefsman et al. 2005): P%d (axis cut at 3x the experiment's peak)" % k,
                     fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(out, "spheric2_P%d.png" % k), dpi=120)
        plt.close(fig)
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    for ax, k in zip(axes.flat, range(1, 5)):
        ax.plot(exp["t"], exp["H%d" % k], color="k", lw=0.8, label="experiment")
        for c, run in enumerate(runs):
            ax.plot(run["gauges"]["t"], run["gauges"]["H%d_m" % k], color=colours[c % 10], lw=0.9, label=run["label"])
        ax.set_title("H%d" % k)
        ax.set_ylabel("h [m]")
        ax.set_xlim(0, 6)
    save_gauge_figure(fig, axes, "t [s]", os.path.join(out, "spheric2_gauges.png"))
    errors = [rms_against(exp["t"], exp["H2"], run["gauges"]["t"], run["gauges"]["H2_m"], (0.0, 6.0))
              / SPHERIC_COLUMN_HEIGHT for run in runs]
    plot_error_against_cost(runs, errors, "H2: RMS height error / 0.55 m over 0-6 s",
                            "SPHERIC benchmark 2: error against cost", os.path.join(out, "spheric2_pareto.png"))


MM_DATA = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "dambreak_2d")


def read_commented_csv(path):
    with open(path) as f:
        lines = [line for line in f if not line.startswith("#")]
    header = [h.split(" [")[0] for h in lines[0].strip().split(",")]
    values = np.array([[float(v) for v in line.strip().split(",")] for line in lines[1:] if line.strip()])
    return {name: values[:, k] for k, name in enumerate(header)}


def martin_moyce_report(study, out):
    front_exp = read_commented_csv(os.path.join(MM_DATA, "martin_moyce_1952_front.csv"))
    height_exp = read_commented_csv(os.path.join(MM_DATA, "martin_moyce_1952_height.csv"))
    results = json.load(open(os.path.join(study, "results.json")))
    runs = []
    for run in results["runs"]:
        runs.append({"label": " / ".join(run["labels"]), "metrics": run["metrics"],
                     "front": read_csv(os.path.join(study, run["folder"], "surge_front.csv"))})
    lines = ["| run | Z - Z_MM at T = 1 | T = 2 | T = 3 | front RMS (T 0.5-3) | eta RMS | wall time [s] | verdict |",
             "|---|---|---|---|---|---|---|---|"]
    for run in runs:
        f = run["front"]
        errors = []
        for T in (1.0, 2.0, 3.0):
            errors.append(np.interp(T, f["T"], f["Z"]) - np.interp(T, front_exp["T"], front_exp["Z"]))
        inside = (front_exp["T"] >= 0.5) & (front_exp["T"] <= 3.0)
        front_rms = np.sqrt(np.mean((np.interp(front_exp["T"][inside], f["T"], f["Z"]) - front_exp["Z"][inside]) ** 2))
        within = height_exp["tau"] <= f["tau"][-1]
        eta_rms = np.sqrt(np.mean((np.interp(height_exp["tau"][within], f["tau"], f["eta"]) -
                                   height_exp["eta"][within]) ** 2))
        lines.append("| %s | %+.3f | %+.3f | %+.3f | %.3f | %.3f | %.0f | %s |"
                     % (run["label"], errors[0], errors[1], errors[2], front_rms, eta_rms, run["metrics"]["wall_time"],
                        run["metrics"]["verdict"]))
    text = "\n".join(lines) + "\n"
    with open(os.path.join(out, "martin_moyce.md"), "w") as f:
        f.write(text)
    print(text)
    fig, (front_ax, height_ax) = plt.subplots(1, 2, figsize=(11, 4.5))
    colours = plt.cm.tab10(np.linspace(0, 1, 10))
    front_ax.plot(front_exp["T"], front_exp["Z"], "ko", ms=4, label="Martin & Moyce 1952")
    height_ax.plot(height_exp["tau"], height_exp["eta"], "ko", ms=4, label="Martin & Moyce 1952")
    for k, run in enumerate(runs):
        f = run["front"]
        front_ax.plot(f["T"], f["Z"], color=colours[k % 10], lw=1.0, label=run["label"])
        height_ax.plot(f["tau"], f["eta"], color=colours[k % 10], lw=1.0, label=run["label"])
    front_ax.set_xlim(0, 3.5)
    front_ax.set_ylim(1, 4.2)
    front_ax.set_xlabel("T = t sqrt(2 g / a)")
    front_ax.set_ylabel("Z = front / a")
    front_ax.set_title("surge front")
    height_ax.set_xlabel("tau = t sqrt(g / a)")
    height_ax.set_ylabel("eta = column height / 2a")
    height_ax.set_title("residual column")
    for ax in (front_ax, height_ax):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "martin_moyce.png"), dpi=120)
    plt.close(fig)


def lobovsky_report(study, out):
    runs = load_runs(study)
    text = table(runs)
    with open(os.path.join(out, "lobovsky.md"), "w") as f:
        f.write(text)
    print(text)
    plot_sensors(runs, out)
    plot_gauges(runs, out)
    plot_pareto(runs, out)


def main():
    cases = {"lobovsky": lobovsky_report, "spheric2": spheric_report, "martin_moyce": martin_moyce_report}
    if len(sys.argv) != 4 or sys.argv[1] not in cases:
        print(__doc__)
        sys.exit(0 if len(sys.argv) == 2 and sys.argv[1] in ("-h", "--help") else 2)
    case, study, out = sys.argv[1:]
    os.makedirs(out, exist_ok=True)
    cases[case](study, out)


if __name__ == "__main__":
    main()
