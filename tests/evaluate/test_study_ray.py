"""A study on a local two-node Ray cluster that loses a node mid-study: several runs at once
on one pool of actors, the lost node's chunks played elsewhere, and every run folder
identical to a local run of its config; then ``matpg ablate --executor ray --address``."""

import threading
import time

import pytest
from typer.testing import CliRunner

from matpg.cli import app
from matpg.evolve.study import run_study
from tests.evaluate.test_study_pool import STUDY, study_file
from tests.helpers import POLL_S, assert_same_run, wait_until


@pytest.mark.slow
def test_study_on_two_nodes_survives_a_lost_node_and_equals_local_runs(tmp_path):
    ray = pytest.importorskip("ray")
    from ray.cluster_utils import Cluster

    from matpg.evaluate.actors import RayActors
    from matpg.evaluate.pool import SharedPool

    if ray.is_initialized():
        pytest.skip("needs a Ray of its own")
    t0 = time.perf_counter()
    local = {p.name: p for p in run_study(study_file(tmp_path, "local"), workers=1,
                                          progress=False)}
    # Node deaths noticed within about a second and a half (default: about 30 s).
    cluster = Cluster(initialize_head=True, head_node_args={
        "num_cpus": 2, "_system_config": {"health_check_initial_delay_ms": 0,
                                          "health_check_period_ms": 500,
                                          "health_check_failure_threshold": 3}})
    worker = cluster.add_node(num_cpus=2)
    try:
        ray.init(address=cluster.address, log_to_driver=False)
        with SharedPool(RayActors(), workers=4) as pool:
            out: dict = {}
            study = threading.Thread(target=lambda: out.update(folders=run_study(
                study_file(tmp_path, "cluster"), pool=pool, runs_at_once=4,
                progress=False)))
            study.start()
            # Mid-study (a quarter of the chunks handed out), while an actor of the
            # worker node plays a chunk: the node dies (its raylet and workers killed).
            while study.is_alive():
                busy = {s.node for s in pool.in_flight()}
                if pool.counts["chunks"] >= 25 and worker.node_id in busy:
                    cluster.remove_node(worker, allow_graceful=False)
                    removed_at = dict(pool.counts)
                    break
                time.sleep(POLL_S)
            else:
                pytest.fail("the study ended before the node could be removed")
            cluster.add_node(num_cpus=2)  # where the replacements go
            study.join(300)
            assert not study.is_alive()
            # replacements start on the new node
            wait_until(lambda: len(pool.worker_pids) >= 4, timeout=120)
            nodes = {s.node for s in pool._up.values()}
            print(f"\nnode removed after {removed_at['chunks']} chunks; at the end: "
                  f"{pool.counts}, up to {pool.peak_requests} requests at once, actors "
                  f"{pool.utilization:.0%} busy; {time.perf_counter() - t0:.0f} s")
            assert pool.counts["lost"] == 2 and pool.counts["requeued"] >= 1
            assert pool.peak_requests >= 2
            assert worker.node_id not in nodes and len(pool._up) == 4  # replaced elsewhere
        folders = out["folders"]
        assert sorted(p.name for p in folders) == sorted(local)
        for f in folders:
            assert_same_run(local[f.name], f)
        # The command line: one run of the study on the cluster, by its address.
        one = "smoke_lexi_matpg_2obs_s1"
        cli_study = study_file(tmp_path, "cli", STUDY)
        result = CliRunner().invoke(app, ["ablate", str(cli_study), "--executor", "ray",
                                          "--address", cluster.address, "--only", one,
                                          "--no-progress"])
        assert result.exit_code == 0, result.output
        assert_same_run(local[one], tmp_path / "cli" / one)
    finally:
        ray.shutdown()
        cluster.shutdown()
