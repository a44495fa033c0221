"""`knobfusion dse compare`: best and worst design per kernel against the CPU backend."""
import pandas as pd
from knobfusion.dse.compare import comparison_rows, cpu_stage_ms, main
from knobfusion.analysis.results_io import write_results_csv


def table():
    base = dict(status="ok", ate=0.016, tracking_failures=0, frames=100)
    rows = [dict(base, ID_x=f"b{i}", kernel="baseline", design=f"baseline:repeat={i}",
                 stage_fuse_ms_median=10.0 + i, stage_raycast_ms_median=40.0,
                 stage_track_ms_median=30.0, kernel_ms=60.0) for i in range(3)]
    rows.append(dict(base, ID_x="bc", kernel="baseline", design="baseline:repeat=0;args=--combined",
                     stage_combined_ms_median=20.0, kernel_ms=50.0))
    for i, ms in enumerate((8.0, 30.0, 12.0)):
        rows.append(dict(base, ID_x=f"f{i}", kernel="depth_fusion", design=f"fusion:d={i}",
                         kernel_ms_median=ms, kernel_ms=ms + 1, stage_fuse_ms_median=ms + 2))
    rows.append(dict(base, ID_x="fx", kernel="depth_fusion", design="fusion:d=9",
                     status="run_failed"))
    for i, ms in enumerate((5.0, 9.0)):  # ICP: only the mean per frame
        rows.append(dict(base, ID_x=f"i{i}", kernel="icp", design=f"icp:d={i}", kernel_ms=ms,
                         stage_track_ms_median=3 * ms + 10))
    rows.append(dict(base, ID_x="c0", kernel="combined", design="combined:d=0",
                     kernel_ms_median=4.0, stage_combined_ms_median=35.0))
    return pd.DataFrame(rows)


def test_best_and_worst_against_the_cpu_stage():
    got = {(r[0], r[1]): r for r in comparison_rows(table())}
    best = got[("Depth Fusion", "best")]
    assert best[2] == "`fusion:d=0`" and best[3] == "8.00" and best[4] == "10.00"
    assert best[5] == "11.00" and best[7] == "0.91" and best[8] == "yes"  # CPU median 11
    assert got[("Depth Fusion", "worst")][2] == "`fusion:d=1`"  # run_failed ones never count
    assert got[("Depth Fusion", "best")][11] == "3 of 4"
    icp = got[("ICP", "best")]
    assert icp[3] == "5.00 (mean)" and icp[4] == "25.00" and icp[7] == "0.83"
    comb = got[("Combined", "best")]
    assert comb[6] == "CPU Combined stage" and comb[7] == "1.75" and comb[8] == "no"


def test_combined_falls_back_to_fuse_plus_raycast():
    t = table()
    t = t[t["ID_x"] != "bc"]
    expected = (51.0, "CPU fuse + raycast stages")  # median fuse 11 + raycast 40
    assert cpu_stage_ms(t[t["kernel"] == "baseline"], "combined") == expected


def test_cli_prints_markdown_and_rejects_tables_without_baseline(tmp_path, capsys):
    write_results_csv(table(), tmp_path / "r.csv")
    assert main([str(tmp_path / "r.csv")]) == 0
    out = capsys.readouterr().out
    assert out.startswith("| kernel | design |") and "median over 3 CPU-backend runs of the same benchmark (1 more" in out
    t = table()
    write_results_csv(t[t["kernel"] != "baseline"], tmp_path / "nobase.csv")
    assert main([str(tmp_path / "nobase.csv")]) == 1
    assert "no CPU baseline rows" in capsys.readouterr().err
