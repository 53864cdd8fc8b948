"""An off-policy Horde: predict what would happen under a target policy while another policy acts.

    python examples/python/off_policy_horde.py [--steps 20000] [--out off_policy_horde.png]

A point wanders on a ring, moved each step by one of two actions chosen at random (the behaviour,
mu = 1/2 each). The question is off-policy: the discounted sum of its position's height if it *always
went clockwise* from now on (gamma = 0.9). GTD(lambda) and off-policy TD(lambda) learn it from the one
stream (a Horde whose question names its target policy), each step weighted by rho = pi(a|s) / mu(a|s)
(2 for clockwise, 0 otherwise), and are compared with the truth: the average return of roll-outs of the
target policy from the same states. A Pipeline then learns the same GTD(lambda) in real time, one
observation at a time, and ends where the batch did. lambda is 0.5: the
trace multiplies by rho gamma lambda each step, and with E[rho^2] = 2 a lambda of 0.9 gives it unbounded
variance, under which both learners diverge (the textbook equations do too).
"""

import argparse

import numpy as np
from numpy.typing import NDArray

import nexting as nx

GAMMA, STEP, NOISE = 0.9, 0.03, 0.01


def height(x: NDArray[np.float64]) -> NDArray[np.float64]:
    return 0.5 + 0.5 * np.sin(2 * np.pi * x)


def truth(x: NDArray[np.float64], rng: np.random.Generator, rollouts: int = 200, horizon: int = 80) -> NDArray[np.float64]:
    """Monte Carlo value of 'always clockwise' from each position in x."""
    pos = np.repeat(x[:, None], rollouts, axis=1)
    total = np.zeros_like(pos)
    for k in range(horizon):
        pos = (pos + STEP + rng.normal(0, NOISE, pos.shape)) % 1.0
        total += GAMMA ** k * height(pos)
    mean: NDArray[np.float64] = total.mean(axis=1)
    return mean


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000)
    parser.add_argument("--out", default="off_policy_horde.png")
    args = parser.parse_args()
    rng = np.random.default_rng(1)

    actions = rng.integers(0, 2, args.steps)  # 0 clockwise, 1 anticlockwise, mu = 1/2
    x = np.empty(args.steps + 1)
    x[0] = 0.0
    for t, a in enumerate(actions):
        x[t + 1] = (x[t] + (STEP if a == 0 else -STEP) + rng.normal(0, NOISE)) % 1.0
    coder = nx.TileCoder([(0.0, 1.0)], [nx.strip(20, 8, [0])], seed=1)
    phis = coder.encode_batch(x[:, None])

    # The question: the height under the target policy "clockwise", pi(clockwise) = 1, pi(anticlockwise) = 0.
    horde = nx.Horde(1, coder.dimension, signals={"height": lambda rows: height(rows[:, 0])},
                     policies=["clockwise"])
    horde.add_signal("height", gamma=GAMMA, lambda_=0.5, policy="clockwise")
    pi = np.where(actions == 0, 1.0, 0.0)  # of the action taken at each step
    mu = np.full(args.steps, 0.5)

    alpha = 0.1 / coder.active_count
    learners = {"GTD(lambda)": horde.make_bank(alpha=alpha, learner="gtd", beta=alpha / 10),
                "off-policy TD(lambda)": horde.make_bank(alpha=alpha)}
    predictions = {name: horde.run(bank, x[:, None], phis, policies={"clockwise": pi}, behaviour=mu)[:, 0]
                   for name, bank in learners.items()}

    # The same GTD(lambda) in real time: a Pipeline takes each observation as it comes, with pi and mu of
    # the action just taken as numbers, and learns exactly what Horde.run learned from the whole batch.
    live = nx.Pipeline(coder, horde, alpha=alpha, learner="gtd", beta=alpha / 10)
    live.start(x[:1])
    for t in range(args.steps):
        live.step(x[t + 1:t + 2], policies={"clockwise": pi[t]}, behaviour=mu[t])
    same = live.predictions[0] == predictions["GTD(lambda)"][-1]
    print(f"a Pipeline stepped in real time ends where Horde.run's batch does: {same}")
    if not same:
        raise SystemExit("the real-time Pipeline and the batch disagree")

    # The truth at 300 sampled times of the last quarter; predictions[t] is v_{t+1}, the value at x[t + 1].
    times = np.sort(rng.choice(np.arange(3 * args.steps // 4, args.steps), 300, replace=False))
    true = truth(x[times + 1], rng)
    for name, v in predictions.items():
        rmse = np.sqrt(np.mean((v[times] - true) ** 2)) * (1 - GAMMA)
        print(f"{name:22s}: normalised RMSE against the Monte Carlo truth {rmse:.4f}")
    constant = np.sqrt(np.mean((true - true.mean()) ** 2)) * (1 - GAMMA)
    print(f"{'best constant':22s}: normalised RMSE {constant:.4f}")

    try:
        import matplotlib
    except ImportError:  # the plot is optional: the figures above are the result
        print("no plot: matplotlib is not installed (pip install 'nexting[plot]', or pip install matplotlib)")
        return
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    order = np.argsort(x[times + 1])
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.plot(x[times + 1][order], true[order], "k-", lw=2, label="truth (Monte Carlo)")
    for name, v in predictions.items():
        ax.plot(x[times + 1][order], v[times][order], ".", label=name)
    ax.set_xlabel("position on the ring")
    ax.set_ylabel("value of 'always clockwise'")
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"saved {args.out}")


if __name__ == "__main__":
    main()
