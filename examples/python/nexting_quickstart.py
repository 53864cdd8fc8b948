"""nexting quickstart: learn to predict the light on the pen simulator, at the paper's four timescales.

    python examples/python/nexting_quickstart.py [--steps 6000] [--out nexting_quickstart.png]

6000 steps are 10 minutes of robot time at 10 Hz. The plot shows the last two minutes: the normalised
Light0 reading, and the 2-second and 8-second predictions against the returns they learn to predict
(each scaled by 1 - gamma, so that all lie on the sensor's own scale).
"""

import argparse

import numpy as np

import nexting as nx

cb = nx.critterbot


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=6000, help="steps of 100 ms (default 6000: 10 minutes)")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", default="nexting_quickstart.png", help="where to save the plot")
    args = parser.parse_args()

    # The robot's raw sensors, and the paper's tile coder over them (n = 6065, 457 active).
    sim = cb.PenSimulator(args.seed)
    raw = np.vstack([sim.sensors, sim.run(args.steps)[0]])  # (T+1) x 53
    coder = cb.tile_coder(args.seed)
    unit = coder.scale(raw)  # the readings as the coder scales them to [0, 1]: what the questions predict

    # Four questions: Light0, as the coder scales it, at 0.1 s, 0.5 s, 2 s and 8 s; one pipeline learns
    # them, each step tile-coding the sensors, computing the cumulants and taking a TD(lambda) step, in C++.
    light = cb.sensor_index("Light0")
    horde = nx.Horde(cb.sensor_count, coder.dimension)
    for gamma in cb.paper_gammas:
        horde.add_sensor(light, gamma=gamma, lambda_=0.9, scaled=True)
    pipeline = nx.Pipeline(coder, horde, alpha=0.1 / coder.active_count)
    pipeline.start(raw[0])
    predictions = pipeline.run(raw[1:])  # row t: v_{t+1}

    # What they predict: the returns G_t of Light0 (row t of the table is G_t, from r_{t+1} = Light0_{t+1}).
    table = nx.eval.returns(unit[1:, [light] * 4], cb.paper_gammas)
    v = predictions[:-1]  # v_1 ... v_{T-1}
    g = table.values[1:]  # G_1 ... G_{T-1}
    defined = table.defined_steps - 1
    last = slice(max(0, defined - 3000), defined)  # the last 5 minutes with known returns
    scale = 1.0 - np.asarray(cb.paper_gammas)
    rmse = np.sqrt(np.mean((v[last] - g[last]) ** 2, axis=0)) * scale
    for gamma, error in zip(cb.paper_gammas, rmse):
        print(f"Light0, gamma = {gamma:<6}: normalised RMSE over the last 5 minutes {error:.4f}")

    try:
        import matplotlib
    except ImportError:  # the plot is optional: the figures above are the result
        print("no plot: matplotlib is not installed (pip install 'nexting[plot]', or pip install matplotlib)")
        return
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    window = slice(max(0, defined - 1200), defined)
    seconds = np.arange(window.start, window.stop) / 10.0
    fig, ax = plt.subplots(figsize=(10, 4.5))
    ax.plot(seconds, unit[1:][window, light], color="0.6", lw=1, label="Light0 (normalised)")
    for k, colour in ((2, "tab:blue"), (3, "tab:red")):
        horizon = 0.1 / scale[k]
        ax.plot(seconds, g[window, k] * scale[k], color=colour, lw=2, alpha=0.35,
                label=f"return, {horizon:.0f} s horizon")
        ax.plot(seconds, v[window, k] * scale[k], color=colour, lw=1.2, label=f"TD(lambda) prediction, {horizon:.0f} s")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("normalised light; returns and predictions x (1 - gamma)")
    ax.set_title(f"Nexting on the pen simulator: {args.steps} steps, {len(pipeline)} GVFs")
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"saved {args.out}")


if __name__ == "__main__":
    main()
