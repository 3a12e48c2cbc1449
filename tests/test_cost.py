"""forcespace.cost: the jobs' cost from Snakemake's benchmark files."""

import math

from forcespace.cost import job_cpu, rule_costs

HEADER = "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"


def _bench(path, wall, cpu):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(HEADER + f"{wall}\t0:00:01\t1\t1\t1\t1\t0\t0\t50\t{cpu}\n")


def test_jobs_are_summed_per_rule_of_one_and_of_many_jobs(tmp_path):
    _bench(tmp_path / "simulate" / "phi0.8_sigma1.tsv", 10.0, 8.0)
    _bench(tmp_path / "simulate" / "phi0.8_sigma2.tsv", 30.0, 20.0)
    _bench(tmp_path / "claims.tsv", 5.0, 1.5)  # a rule of one job: RULE.tsv
    table = rule_costs(tmp_path).set_index("rule")
    assert table.loc["simulate"].tolist() == [2, 40.0, 28.0]
    assert table.loc["claims"].tolist() == [1, 5.0, 1.5]
    assert job_cpu(tmp_path / "simulate" / "phi0.8_sigma2.tsv") == 20.0
    assert math.isnan(job_cpu(tmp_path / "simulate" / "phi0.8_sigma5.tsv"))  # no file: a resumed job
    assert rule_costs(tmp_path / "none").empty
