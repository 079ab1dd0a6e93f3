"""Tests of the report stage: metrics with known truth, the page from a fake tree, Chromium."""

from __future__ import annotations

import json
import math
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from report_fixture import KNOWN_ANGLE_ERR_MAX_RAD, write_results_tree

from sts_pipeline import cli
from sts_pipeline.errors import InputError
from sts_pipeline.report import (
    METRIC_COLUMNS,
    SECTIONS,
    SUMMARY_COLUMNS,
    FigurePlan,
    SkipRegistry,
    build_report,
    computed_metrics,
    configured_methods,
    json_metrics,
    method_from_key,
    reduce_max,
    reduce_rms,
)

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


# ------------------------------------------------------------------ pure core
def test_configured_methods_mirror_the_workflow():
    cfg = yaml.safe_load((Path(__file__).resolve().parents[2] / "config" / "ci.yaml").read_text())
    keys = [m.key for m in configured_methods(cfg["simulate"], cfg["baseline"])]
    grid = [
        f"{a}_{p}_analytic"
        for a in ("one", "two")
        for p in ("none", "inertia", "moore_penrose", "general")
    ]
    assert keys == [
        *grid,
        "triple_none_analytic",
        "one_inertia_qp",
        "one_inertia_qpweak",
        "one_inertia_qplimit",
        "baseline",
    ]
    no_extras = configured_methods(
        {"approaches": ["two"], "postures": ["general"], "controllers": ["analytic"]}, {}
    )
    assert [m.key for m in no_extras] == ["two_general_analytic"]


def test_method_labels_and_families():
    assert method_from_key("one_moore_penrose_analytic").posture == "moore_penrose"
    weak = method_from_key("one_inertia_qpweak", knee_strength=0.6)
    assert weak.family == "qp_whatif" and "60 %" in weak.label
    limit = method_from_key("one_inertia_qplimit", knee_min_rad=0.0)
    assert limit.family == "qp_limit" and "0 deg" in limit.label
    assert method_from_key("triple_none_analytic").family == "triple"
    assert method_from_key("baseline").family == "baseline"


def test_reductions_are_exact():
    assert reduce_max({"phi1": -0.3, "phi2": 0.2, "phi3": None}) == 0.3
    assert reduce_max(None) is not None and math.isnan(reduce_max(None))
    assert reduce_rms([3.0, 4.0]) == pytest.approx(math.sqrt(12.5), rel=1e-15)
    assert reduce_rms(0.25) == 0.25


def test_json_metrics_reads_the_simulate_contract():
    summary = {
        "metrics": {
            "angle_err_max_rad": {"phi1": 0.01, "phi2": 0.04, "phi3": 0.02, "phi4": 0.0},
            "angle_err_rms_rad": {"phi1": 3.0, "phi2": 4.0, "phi3": 0.0, "phi4": 0.0},
            "rate_err_max_rad_s": {"phi1": 0.5},
            "head_pos_err_max_m": 0.003,
            "e2_max_Nm_per_side": {"hip": 5.0, "knee": -17.0, "ankle": 24.0, "toe": 2.4},
            "peak_tau_Nm_per_side": {"hip": 90.0, "knee": -67.0, "ankle": 37.0, "toe": None},
        },
        "wall_time_s": 0.012,
        "cost_history": [10.0, 8.0, 7.5],
        "nit": 2,
    }
    m = json_metrics(summary)
    assert m["angle_err_max_rad"] == 0.04
    assert m["angle_err_rms_rad"] == pytest.approx(math.sqrt(25 / 4), rel=1e-15)
    assert m["rate_err_max_rad_s"] == 0.5
    assert m["e2_max_knee_Nm_per_side"] == 17.0
    assert m["peak_tau_knee_Nm_per_side"] == 67.0
    assert "peak_tau_toe_Nm_per_side" not in m  # null stays absent, never 0
    assert (m["cost_initial"], m["cost_final"], m["n_iterations"]) == (10.0, 7.5, 2.0)
    assert m["compute_time_s"] == 0.012


def test_computed_metrics_known_truth():
    """Simulation = reference + known offsets on the same clock: exact maxima and RMS."""
    t = np.linspace(0.0, 2.0, 201)
    phi = np.stack([np.pi + 0.1 * np.sin(t * (i + 1)) for i in range(4)], axis=1)
    ref = pd.DataFrame({"time_s": t, **{f"phi{i + 1}_rad": phi[:, i] for i in range(4)}})
    offset = np.zeros_like(phi)
    offset[:, 2] = 0.03 * np.sin(np.pi * t / 2.0)  # max 0.03 at t = 1
    sim = pd.DataFrame(
        {"time_s": t, **{f"phi{i + 1}_rad": phi[:, i] + offset[:, i] for i in range(4)}}
    )
    sim["head_x_m"], sim["head_x_m_des"] = 0.3 + 0.0 * t, 0.3 + 0.0 * t
    sim["head_y_m"], sim["head_y_m_des"] = 1.5 + 0.004 * t / 2, 1.5 + 0.0 * t
    tau_ref = 50 * np.sin(t)
    sim["tau_knee_Nm_per_side"] = tau_ref + 2.0
    inv = pd.DataFrame(
        {
            "time_s": t,
            "tau_knee_model_Nm_per_side": tau_ref,
            "tau_knee_measured_Nm_per_side": tau_ref - 1,
        }
    )
    sim["tau_toe_Nm_per_side"] = np.nan  # the triple pendulum has no toe torque
    m = computed_metrics(sim, reference=ref, invdyn=inv)
    assert m["angle_err_max_rad"] == pytest.approx(0.03, rel=1e-12)
    expected_rms = math.sqrt(np.mean(offset**2))
    assert m["angle_err_rms_rad"] == pytest.approx(expected_rms, rel=1e-12)
    assert m["head_pos_err_max_m"] == pytest.approx(0.004, rel=1e-12)
    assert m["head_x_dev_max_m"] == 0.0
    assert m["e2_max_knee_Nm_per_side"] == pytest.approx(2.0, rel=1e-12)
    assert m["e3_max_knee_Nm_per_side"] == pytest.approx(3.0, rel=1e-12)
    assert m["peak_tau_knee_Nm_per_side"] == pytest.approx(np.max(np.abs(tau_ref + 2)), rel=1e-12)
    assert "e2_max_hip_Nm_per_side" not in m
    assert "peak_tau_toe_Nm_per_side" not in m  # all NaN: absent, and no warning


def test_skip_registry_most_specific_first(tmp_path):
    path = tmp_path / "skipped.yaml"
    path.write_text(
        yaml.safe_dump(
            [
                {"stage": "simulate", "subject": "s", "reason": "general"},
                {
                    "stage": "simulate",
                    "subject": "s",
                    "trial": "t",
                    "run": "one_none_analytic",
                    "reason": "specific",
                },
            ]
        )
    )
    reg = SkipRegistry.from_files([path])
    assert reg.reason("simulate", "s", "t", "one_none_analytic") == "specific"
    assert reg.reason("simulate", "s", "t", "two_none_analytic") == "general"
    assert reg.reason("contact", "s") is None
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps([{"subject": "s"}]))
    with pytest.raises(InputError, match="without 'stage'"):
        SkipRegistry.from_files([bad])


def test_a_failing_figure_is_reported_not_fatal(tmp_path):
    plan = FigurePlan(tmp_path)
    good = plan.add("good.png", "a good one", lambda p: p.write_bytes(b"png"))
    bad = plan.add("bad.png", "a bad one", lambda p: 1 / 0)
    plan.run()
    page = plan.substitute(f"<main>{good}{bad}</main>")
    assert plan.failed == {"bad.png": "ZeroDivisionError: division by zero"}
    assert '<img src="figures/good.png"' in page
    assert "figure not available: ZeroDivisionError" in page and "bad.png" not in page
    assert "<!--FIG:" not in page


# ------------------------------------------------------------- whole report
@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """The report of the fixture tree, through the command line as the workflow runs it."""
    root = tmp_path_factory.mktemp("report")
    config = write_results_tree(root)
    out = root / "results" / "report"
    rc = cli.main(
        [
            "-q",
            "report",
            "--results",
            str(root / "results"),
            "--config",
            str(root / "config.yaml"),
            "--out",
            str(out),
            "--skipped",
            str(root / "skipped.json"),
            "--logs",
            str(root / "no-logs-here"),
        ]
    )
    assert rc == 0
    return {"root": root, "out": out, "config": config}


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


def test_summary_one_row_per_configured_method(built):
    csv = pd.read_csv(built["out"] / "summary.csv", keep_default_na=True)
    assert list(csv.columns) == list(SUMMARY_COLUMNS)
    cfg = built["config"]
    n_methods = len(configured_methods(cfg["simulate"], cfg["baseline"]))
    runs = csv[csv["status"] != "reference"]
    assert len(runs) == n_methods * 2  # ci/trial02 and nochair/walk01
    assert len(csv[csv["status"] == "reference"]) == 4
    ci = runs[runs["subject"] == "ci"]
    assert (ci["status"] == "ok").all()
    assert ci["variant"].is_unique
    nochair = runs[runs["subject"] == "nochair"].set_index("variant")
    skipped = nochair[nochair["status"] == "skipped"]
    assert sorted(skipped["reason"]) == ["no chair plate", "no rise in the recording"]
    assert (nochair["status"].isin(["skipped", "missing"])).all()
    assert nochair[nochair["status"] == "missing"]["reason"].str.contains("output not found").all()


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


def test_report_tolerates_an_empty_results_tree(tmp_path):
    cfg = {
        "subjects": {"s": {"trials": {"t1": "x.c3d"}, "chair_plate": "none", "mass_kg": 60}},
        "simulate": {
            "approaches": ["one"],
            "postures": ["inertia", "general"],
            "controllers": ["analytic"],
        },
        "baseline": {"enabled": True},
    }
    (tmp_path / "config.yaml").write_text(yaml.safe_dump(cfg))
    (tmp_path / "results").mkdir()
    summary, failed = build_report(
        results=tmp_path / "results",
        config_path=tmp_path / "config.yaml",
        out=tmp_path / "results" / "report",
    )
    runs = summary[summary["status"] != "reference"]
    assert list(runs["status"]) == ["missing"] * 3
    assert runs["reason"].str.startswith("not run (no sagittal output)").all()
    assert failed == {}
    page = (tmp_path / "results" / "report" / "index.html").read_text()
    assert "no chair plate" in page

    # the workflow's job logs explain failures: the error line becomes the reason
    logs = tmp_path / "logs"
    (logs / "simulate" / "s" / "t1").mkdir(parents=True)
    (logs / "simulate" / "s" / "t1" / "one_general_analytic.log").write_text(
        "12:00:00 INFO sts_pipeline.simulate: simulate ...\n"
        "sts simulate: error: x.parquet: simulation stopped: diverged (at t = 2.2 s)\n"
    )
    (logs / "ingest" / "s").mkdir(parents=True)
    (logs / "ingest" / "s" / "t1.log").write_text("sts ingest: error: x.c3d: file not found\n")
    summary, _ = build_report(
        results=tmp_path / "results",
        config_path=tmp_path / "config.yaml",
        out=tmp_path / "results" / "report",
        logs_dir=logs,
    )
    runs = summary[summary["status"] != "reference"].set_index("posture")
    assert runs.loc["general", "status"] == "failed"
    assert "diverged (at t = 2.2 s)" in runs.loc["general", "reason"]
    assert runs.loc["inertia", "status"] == "missing"
    assert "ingest error: x.c3d: file not found" in runs.loc["inertia", "reason"]


def test_cli_help_and_bad_config(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["report", "--help"])
    assert exc.value.code == 0
    text = capsys.readouterr().out
    for word in ("summary.csv", "index.html", "--skipped", "--results", "--config"):
        assert word in text
    (tmp_path / "results").mkdir()
    rc = cli.main(
        ["report", "--results", str(tmp_path / "results"), "--config", str(tmp_path / "nope.yaml")]
    )
    assert rc == 2
    assert "config file not found" in capsys.readouterr().err
    assert not (tmp_path / "results" / "report").exists()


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
