"""Fleet replay on a Dask cluster (--dask ADDR): a dask.distributed.LocalCluster stands in for
an existing cluster; its rows must be those of the local run, log for log (timings aside).
dask[distributed] is a test prerequisite (pyproject.toml's test extras): missing, this fails."""
import os

import fleet_logs as F


def test_rows_on_a_local_cluster_are_those_of_the_local_run(tmp_path):
    from distributed import LocalCluster
    F.harness()
    logs = F.archive(str(tmp_path / "logs"))
    local = F.replay(["--jobs", "2", "--out", str(tmp_path / "local"), "--json", str(tmp_path / "local.json"), logs])
    assert local.returncode == 0, local.stdout + local.stderr
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                      host="127.0.0.1") as cluster:
        r = F.replay(["--dask", cluster.scheduler_address, "--out", str(tmp_path / "dask"), "--json",
                      str(tmp_path / "dask.json"), logs])
        assert r.returncode == 0, r.stdout + r.stderr
        a, b = F.results(tmp_path / "local.json"), F.results(tmp_path / "dask.json")
        assert set(a) == set(b) == set(F.GOOD) | set(F.BAD)
        for n in a:
            assert F.without_timings(a[n]) == F.without_timings(b[n]), n
        for n in F.GOOD:   # the workers wrote each log's PNG and row where the run said
            assert os.path.getsize(b[n]["png"]) > 10_000 and b[n]["png"].startswith(str(tmp_path / "dask"))
            assert os.path.exists(tmp_path / "dask" / "logs" / n / "row.json")
        # and resume works there too: a second run reuses every row
        r = F.replay(["--dask", cluster.scheduler_address, "--out", str(tmp_path / "dask"), "--json",
                      str(tmp_path / "dask.json"), logs])
        assert r.returncode == 0 and all(x["reused"] for x in F.results(tmp_path / "dask.json").values())
