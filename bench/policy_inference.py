"""SVR policy cost: fit time, and inference per control step against the physics of a step.

Collects haptic demonstrations of one produce in the real sim, fits ``svr-wht-v1``
(the largest input: 3 lags x 38 features), then times per control step:

- graspcamp's inference: one kernel row + one product for all 11 outputs;
- the same model through scikit-learn's ``predict`` (11 fitted ``SVR``, one call each);
- the physics of one control step (``env.step``: 10 MuJoCo substeps, contacts);
- a whole SVR-driven ``act``, observation to action.

The headline is inference / physics: it must stay well under 1.
"""

from __future__ import annotations

import time
from typing import Any

from bench.reporting import repeat, summarize

OBJECT = "navel_orange"


def run(quick: bool) -> dict[str, Any]:
    import gymnasium as gym

    import workers.sim
    from workers.demonstrations.collect import collect_demonstrations
    from workers.policies.svr import load_model, svr_wht
    from workers.policies.svr_model import demo_xy

    n_demos = 10 if quick else 50
    t0 = time.perf_counter()
    demos = collect_demonstrations(OBJECT, source="haptic", count=n_demos, seed=1)
    collect_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    artifact = svr_wht.fit([demos], object_id=OBJECT, policy_params={}, train={}, seed=0)
    fit_s = time.perf_counter() - t0
    staged = load_model(artifact)
    # a control step evaluates the current stage's model: time the largest (worst case)
    stage, model = max(staged.models.items(), key=lambda kv: kv[1].n_support)

    accepted = demos.accepted()
    x, _ = demo_xy(accepted[0], staged.lags)
    probes = x[:: max(1, len(x) // 50)]
    n_calls = 200 if quick else 1000

    def ours() -> None:
        for i in range(n_calls):
            model.predict(probes[i % len(probes)])

    ours_us = summarize(t / n_calls * 1e6 for t in repeat(ours, 5))

    # scikit-learn's predict on the same problem: 11 SVRs fitted on the same rows
    from sklearn.svm import SVR

    z = model.sv  # support vectors already in the model's feature space
    yz = model.predict_standardized(z)
    refs = [SVR(kernel="rbf", gamma=model.gamma, C=staged.meta["fit"]["C"]).fit(z, yz[:, o])
            for o in range(yz.shape[1])]
    zp = model.transform(probes)
    sk_calls = max(20, n_calls // 10)

    def sklearn_predict() -> None:
        for i in range(sk_calls):
            row = zp[i % len(zp)][None, :]
            for r in refs:
                r.predict(row)

    sk_us = summarize(t / sk_calls * 1e6 for t in repeat(sklearn_predict, 3))

    env = gym.make(workers.sim.ENV_ID, object=OBJECT, reward="none")
    u: Any = env.unwrapped
    env.reset(seed=0)
    hold = u.hold_action()
    n_steps = 100 if quick else 300

    def physics() -> None:
        env.reset(seed=0)
        for _ in range(n_steps):
            env.step(hold)

    phys_us = summarize(t / n_steps * 1e6 for t in repeat(physics, 3))

    from workers.policies.svr import SVRPolicy

    policy = SVRPolicy(staged, {})
    obs, _ = env.reset(seed=0)
    from workers.sim.context import produce_context

    policy.reset(produce_context(u))
    for _ in range(round(u.plan.phase("approach").end_s / u.dt) + 1):
        policy.act(obs)  # past the planned approach: every timed act runs the SVR

    def act() -> None:
        for _ in range(n_calls):
            policy.act(obs)

    act_us = summarize(t / n_calls * 1e6 for t in repeat(act, 5))
    env.close()
    ratio = ours_us["min"] / phys_us["min"]
    return {
        "title": f"SVR-WHT inference vs physics per control step ({OBJECT}, {n_demos} demos)",
        "rows": [
            {"case": "graspcamp predict (numpy RBF expansion)", "us_per_step": ours_us["min"]},
            {"case": "graspcamp act (obs -> action)", "us_per_step": act_us["min"]},
            {"case": "sklearn SVR.predict x 11 outputs", "us_per_step": sk_us["min"]},
            {"case": "physics env.step (10 substeps)", "us_per_step": phys_us["min"]},
        ],
        "ratios": [{"metric": "us_per_step", "baseline": "physics env.step (10 substeps)"}],
        "figures": {
            "inference_us_per_step": ours_us["min"], "act_us_per_step": act_us["min"],
            "sklearn_us_per_step": sk_us["min"], "physics_us_per_step": phys_us["min"],
            "inference_over_physics": ratio, "fit_s": fit_s, "collect_s": collect_s,
            "n_support_largest_stage": model.n_support, "largest_stage": stage,
            "n_support_all_stages": staged.n_support, "n_train": staged.meta["n_train"],
            "n_demos": n_demos, "n_accepted": len(accepted),
        },
        "goals": {"inference_over_physics": "well under 1 (< 0.25)"},
        "bound_by": "the kernel row: n_support (of the stage) x 114 multiply-adds per step",
        "notes": [
            "timings are noisy: several engineers share this 2-core machine; min of repeats shown",
            "physics is a hand holding still above the table: contact-rich steps cost more, "
            "so the ratio is an upper bound",
        ],
    }


if __name__ == "__main__":
    import json
    import sys

    from bench.reporting import OUT_DIR, write_json

    result = run("--quick" in sys.argv)
    write_json(OUT_DIR / "policy_inference.json", result)
    print(json.dumps(result["figures"], indent=2))
