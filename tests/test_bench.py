"""The benchmark returns its documented numbers (a tiny budget; timings are not checked)."""

from matpg.bench import format_bench, run_bench

POSITIVE = ("floor_steps_per_s", "matpg_steps_per_s_1", "matpg_steps_per_s", "ratio",
            "scaling", "ratio_cpu", "utilization", "ns_per_instruction",
            "instructions_per_act", "act_us_per_obs")


def test_run_bench_returns_positive_numbers():
    r = run_bench("HalfCheetah-v5", workers=2, seconds=0.05, n_roots=12, sims=4, repeats=1,
                  max_steps=20)
    assert r["env"] == "HalfCheetah-v5" and r["workers"] == 2
    for key in POSITIVE:
        assert r[key] > 0, key
    assert r["ns_per_instruction_marginal"] >= 0
    assert r["steps"] == r["episodes"] * 20
    assert "floor" in format_bench(r)
