"""Tests of the whole report: the page from a fake results tree, summary.csv, Chromium."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from report_fixture import KNOWN_ANGLE_ERR_MAX_RAD, write_results_tree

from sts_pipeline import cli
from sts_pipeline.report.build import build_report
from sts_pipeline.report.sections import SECTIONS
from sts_pipeline.report.summary import METRIC_COLUMNS, SUMMARY_COLUMNS, json_metrics

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]


# ------------------------------------------------------------- whole report
@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """The report of the fixture tree, through the command line as the workflow runs it."""
    root = tmp_path_factory.mktemp("report")
    written = write_results_tree(root)
    out = root / "results" / "report"
    rc = cli.main(
        [
            "-q",
            "report",
            "--results",
            str(root / "results"),
            "--out",
            str(out),
            "--skipped",
            str(root / "skipped.json"),
            "--logs",
            str(root / "no-logs-here"),
        ]
    )
    assert rc == 0
    return {"root": root, "out": out, "written": written}


def test_report_builds_every_section_and_figure(built):
    out = built["out"]
    page = (out / "index.html").read_text()
    assert "figures that failed" not in page and "figure not available" not in page
    for sid, _ in SECTIONS:
        assert f'<section id="{sid}">' in page, sid
    srcs = re.findall(r'<img src="([^"]+)"', page)
    assert len(srcs) >= 25
    for src in srcs:
        assert (out / src).is_file(), src
    assert any(s.endswith(".gif") for s in srcs)
    assert "<!--FIG:" not in page  # every placeholder was substituted
    for tag in ("section", "table", "tr", "td", "figure", "details", "div", "ul", "p", "a"):
        opened = len(re.findall(rf"<{tag}[ >]", page))
        assert opened == page.count(f"</{tag}>"), tag  # balanced markup
    assert not list(out.parent.glob(".report.*"))  # no staging leftovers


def test_summary_one_row_per_result_found(built):
    """One row per simulate/baseline JSON found plus the runs the skip file names; no config."""
    csv = pd.read_csv(built["out"] / "summary.csv", keep_default_na=True)
    assert list(csv.columns) == list(SUMMARY_COLUMNS)
    runs = csv[csv["status"] != "reference"]
    assert len(runs) == len(built["written"]) + 1  # + the skip file's nochair baseline
    assert len(csv[csv["status"] == "reference"]) == 4
    ci = runs[runs["subject"] == "ci"]
    assert len(ci) == 13 and (ci["status"] == "ok").all()
    assert ci["variant"].is_unique
    weak = ci.set_index("method").loc["qp_whatif"]
    assert "knee strength 60 %" in weak["variant"]  # from the run's method block
    nochair = runs[runs["subject"] == "nochair"]
    assert (nochair["status"] == "skipped").all()
    assert sorted(nochair["reason"]) == ["no chair plate", "no rise in the recording"]


def test_summary_no_nan_where_a_value_exists(built):
    """Every metric a stage JSON gives is in summary.csv, equal to 9 significant digits."""
    res = built["root"] / "results"
    csv = pd.read_csv(built["out"] / "summary.csv")
    ok = csv[(csv["status"] == "ok")]
    for row in ok.to_dict("records"):
        if row["method"] == "baseline":
            js = json.loads((res / "baseline" / "ci" / "trial02.json").read_text())
        else:
            key = f"{row['approach']}_{row['posture']}_{row['controller']}"
            js = json.loads((res / "simulate" / "ci" / "trial02" / f"{key}.json").read_text())
        expected = json_metrics(js)
        assert expected, row["variant"]
        for col, value in expected.items():
            assert np.isfinite(row[col]), (row["variant"], col)
            assert row[col] == pytest.approx(value, rel=1e-8), (row["variant"], col)
        # quantities the time series hold are filled even where the JSON is silent
        for col in ("angle_err_max_rad", "angle_err_rms_rad", "peak_tau_hip_Nm_per_side"):
            assert np.isfinite(row[col]), (row["variant"], col)
    assert set(METRIC_COLUMNS) <= set(csv.columns)
    text = (built["out"] / "summary.csv").read_text().lower()
    assert "nan" not in text


def test_summary_reproduces_known_angle_errors(built):
    csv = pd.read_csv(built["out"] / "summary.csv")
    ok = csv[(csv["status"] == "ok") & (csv["method"] != "baseline")]
    for row in ok.to_dict("records"):
        key = f"{row['approach']}_{row['posture']}_{row['controller']}"
        assert row["angle_err_max_rad"] == pytest.approx(KNOWN_ANGLE_ERR_MAX_RAD[key], rel=1e-5)
    base = csv[csv["method"] == "baseline"].set_index("subject").loc["ci"]
    # degree-elevation iterations (len of "iterations"), not the optimiser's "nit"
    assert (base["n_iterations"], base["cost_initial"], base["cost_final"]) == (2, 8.5e5, 8.0e5)
    assert np.isfinite(base["head_pos_err_max_m"])  # recomputed through the model
    thesis = csv[csv["status"] == "reference"].set_index("variant")
    one = thesis.loc["thesis: OSC approach one, inertia-weighted"]
    assert one["head_pos_err_max_m"] == 0.004
    assert one["angle_err_max_rad"] == pytest.approx(np.deg2rad(2.0), rel=1e-5)


def test_summary_joint_angle_errors_and_verdicts(built):
    """The fixture's offsets (0.2, 1, -0.6, 0.3) x amplitude on phi1..phi4 give joint-angle
    errors ankle |0.2 - 1| = 0.8, knee |-0.6 - 1| = 1.6, hip |-0.6 - 0.3| = 0.9 times the
    amplitude (recomputed by the report against the sagittal table interpolated onto the
    run's clock, hence 1 %: the fixture's JSONs do not carry them); the
    verdicts are the JSONs', the real-time factor simulated s / compute s."""
    csv = pd.read_csv(built["out"] / "summary.csv", keep_default_na=False)
    ok = csv[(csv["status"] == "ok") & ~csv["method"].isin(["baseline", "triple"])]
    assert len(ok) == 11
    for row in ok.to_dict("records"):
        amp = KNOWN_ANGLE_ERR_MAX_RAD[f"{row['approach']}_{row['posture']}_{row['controller']}"]
        for joint, factor in (("ankle", 0.8), ("knee", 1.6), ("hip", 0.9)):
            assert float(row[f"{joint}_angle_err_max_rad"]) == pytest.approx(factor * amp, rel=1e-2)
        assert float(row["joint_angle_err_max_rad"]) == pytest.approx(1.6 * amp, rel=1e-2)
        assert row["verdict"] == ("implausible" if amp > 0.15 else "plausible")
        assert ("centre of pressure" in row["verdict_reasons"]) == (amp > 0.15)
        assert float(row["real_time_factor"]) == pytest.approx(
            float(row["simulated_s"]) / float(row["compute_time_s"])
        )
    cols = list(csv.columns)
    assert cols.index("knee_angle_err_max_rad") < cols.index("angle_err_max_rad")
    thesis = csv[csv["status"] == "reference"].set_index("variant")
    assert float(thesis.loc["thesis: OSC approach one, inertia-weighted", "real_time_factor"]) == (
        pytest.approx(7.0 / 42.0)
    )
    page = (built["out"] / "index.html").read_text()
    # implausible runs are sorted after the plausible ones of their trial, never green
    assert page.index("OSC approach one (x, y, φ), inertia-weighted") < page.index(
        "OSC approach one (x, y, φ), no posture control"
    )
    assert "Real-time factor" in page and "_ground.png" in page


def test_report_tolerates_an_empty_results_tree(tmp_path):
    (tmp_path / "results").mkdir()
    summary, failed = build_report(
        results=tmp_path / "results", out=tmp_path / "results" / "report"
    )
    assert (summary["status"] == "reference").all()  # nothing found: only the thesis rows
    assert failed == {}
    assert (tmp_path / "results" / "report" / "index.html").is_file()

    # the workflow's job logs explain failures: the error line becomes the reason
    logs = tmp_path / "logs"
    (logs / "simulate" / "s" / "t1").mkdir(parents=True)
    (logs / "simulate" / "s" / "t1" / "one_general_analytic.log").write_text(
        "12:00:00 INFO sts_pipeline.simulate: simulate ...\n"
        "sts simulate: error: x.parquet: simulation stopped: diverged (at t = 2.2 s)\n"
    )
    (logs / "ingest" / "s").mkdir(parents=True)
    (logs / "ingest" / "s" / "t2.log").write_text("sts ingest: error: x.c3d: file not found\n")
    summary, _ = build_report(
        results=tmp_path / "results", out=tmp_path / "results" / "report", logs_dir=logs
    )
    runs = summary[summary["status"] != "reference"]
    assert len(runs) == 1
    run = runs.iloc[0]
    assert (run["subject"], run["trial"], run["status"]) == ("s", "t1", "failed")
    assert "diverged (at t = 2.2 s)" in run["reason"]
    assert "one_general_analytic" in run["variant"]
    page = (tmp_path / "results" / "report" / "index.html").read_text()
    assert "ingest error: x.c3d: file not found" in page  # trial t2: why it has no sagittal


def test_cli_help_and_bad_results(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["report", "--help"])
    assert exc.value.code == 0
    text = capsys.readouterr().out
    for word in ("summary.csv", "index.html", "--skipped", "--results", "--logs"):
        assert word in text
    assert "--config" not in text  # the report reads the results, never the workflow config
    rc = cli.main(["report", "--results", str(tmp_path / "nope")])
    assert rc == 2
    assert "results directory not found" in capsys.readouterr().err
    assert not (tmp_path / "nope").exists()


# ---------------------------------------------------------------- Chromium
_CHECK_SCRIPT = """
<script>
window.addEventListener('load', function () {
  var imgs = Array.prototype.slice.call(document.images);
  var broken = imgs.filter(function (i) { return !(i.complete && i.naturalWidth > 0); });
  var d = document.createElement('div');
  d.id = 'img-check';
  d.setAttribute('data-total', imgs.length);
  d.setAttribute('data-broken', broken.length);
  d.textContent = broken.map(function (i) { return i.getAttribute('src'); }).join(' ');
  document.body.appendChild(d);
});
</script>
"""


def _render(page: Path, tmp: Path) -> tuple[str, str]:
    """Load ``page`` in headless Chromium: (DOM after load, stderr log)."""
    proc = subprocess.run(
        [
            str(CHROMIUM),
            *CHROMIUM_FLAGS,
            f"--user-data-dir={tmp / 'profile'}",
            "--enable-logging=stderr",
            "--v=0",
            "--run-all-compositor-stages-before-draw",
            "--virtual-time-budget=15000",
            "--dump-dom",
            page.as_uri(),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    return proc.stdout, proc.stderr


def _checked_copy(index: Path, name: str) -> Path:
    copy = index.with_name(name)
    copy.write_text(index.read_text().replace("</body>", _CHECK_SCRIPT + "</body>"))
    return copy


def _img_check(dom: str) -> tuple[int, int, str]:
    m = re.search(r'<div id="img-check" data-total="(\d+)" data-broken="(\d+)">([^<]*)</div>', dom)
    assert m, "image check did not run"
    return int(m.group(1)), int(m.group(2)), m.group(3)


def _console_errors(log: str) -> list[str]:
    return [
        ln
        for ln in log.splitlines()
        if "Uncaught" in ln or "ERROR:CONSOLE" in ln or ("CONSOLE" in ln and "error" in ln.lower())
    ]


@pytest.mark.skipif(
    not CHROMIUM.is_file(), reason="headless Chromium (/usr/bin/chromium) not installed"
)
def test_chromium_detects_broken_images_and_errors(tmp_path):
    """The browser check itself can fail: a broken image and a script error are caught."""
    (tmp_path / "ok.png").write_bytes(_tiny_png())
    page = tmp_path / "index.html"
    page.write_text(
        '<!DOCTYPE html><html><body><img src="ok.png"><img src="missing.png">'
        "<script>undefined_function();</script></body></html>"
    )
    dom, log = _render(_checked_copy(page, "_check.html"), tmp_path)
    total, broken, which = _img_check(dom)
    assert (total, broken, which.strip()) == (2, 1, "missing.png")
    assert _console_errors(log)


@pytest.mark.skipif(
    not CHROMIUM.is_file(), reason="headless Chromium (/usr/bin/chromium) not installed"
)
def test_chromium_renders_the_report(built, tmp_path):
    out = built["out"]
    dom, log = _render(_checked_copy(out / "index.html", "_check.html"), tmp_path)
    (out / "_check.html").unlink()
    total, broken, which = _img_check(dom)
    n_img = len(re.findall(r"<img ", (out / "index.html").read_text()))
    assert total == n_img and total >= 25
    assert broken == 0, which
    assert _console_errors(log) == []
    for sid, name in SECTIONS:
        assert f'id="{sid}"' in dom and name in dom
    shot = tmp_path / "report.png"
    subprocess.run(
        [str(CHROMIUM), *CHROMIUM_FLAGS, f"--user-data-dir={tmp_path / 'profile2'}",
         f"--screenshot={shot}",
         "--window-size=1280,4000", "--hide-scrollbars", (out / "index.html").as_uri()],
        capture_output=True, timeout=120, check=False,
    )  # fmt: skip
    assert shot.is_file()
    header = shot.read_bytes()[:24]
    assert header[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = int.from_bytes(header[16:20], "big"), int.from_bytes(header[20:24], "big")
    assert (width, height) == (1280, 4000)
    keep = Path(__file__).resolve().parents[2] / "results" / "test_report_screenshot.png"
    if keep.parent.is_dir():
        shutil.copyfile(shot, keep)


def _tiny_png() -> bytes:
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(0.2, 0.2))
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    return buf.getvalue()
