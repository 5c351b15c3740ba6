"""Circuits and user tracks (issue 13): lengths, curvature, validation, corners."""

import json
import math

import hypothesis.strategies as hst
import numpy as np
import pytest
from hypothesis import given, settings

from motodyn_core import tracks as T
from motodyn_core.cli import main
from motodyn_core.errors import ValidationError

# Closed lengths of the centre lines, data README (motodyn_core/data/tracks/README.md).
README_LENGTH = {"sepang": 5537.4, "brands-hatch": 3904.5, "spielberg": 4315.4,
                 "silverstone": 5886.8, "austin": 5507.5}
# Officially numbered turns of each layout (circuits' own maps).
PUBLISHED_CORNERS = {"sepang": 15, "brands-hatch": 9, "spielberg": 10, "silverstone": 18,
                     "austin": 20}


def csv_text(x, y, header="x_m,y_m"):
    rows = "\n".join(f"{float(a)!r},{float(b)!r}" for a, b in zip(x, y))
    return (header + "\n" if header else "") + rows + "\n"


def circle(radius, n, phase=0.0, clockwise=False):
    a = phase + 2.0 * np.pi * np.arange(n) / n
    if clockwise:
        a = -a
    return radius * np.cos(a), radius * np.sin(a)


def rounded_rectangle(lx, ly, radius, spacing):
    """Points every ~spacing m on straights lx, ly joined by quarter circles (anticlockwise).

    Returns x, y [m] and the distances [m] at which the 8 pieces begin (and the total).
    """
    pieces = [lx, radius * np.pi / 2, ly, radius * np.pi / 2] * 2
    edges = np.concatenate([[0.0], np.cumsum(pieces)])
    n = int(edges[-1] / spacing)
    s = edges[-1] * np.arange(n) / n
    j = np.searchsorted(edges, s, side="right") - 1
    u = s - edges[j]
    side = j // 2                      # 0..3: heading 0, pi/2, pi, 3pi/2 at its straight
    heading0 = side * np.pi / 2
    corners = np.array([[lx, 0.0], [lx, ly], [0.0, ly], [0.0, 0.0]])   # arc centres
    starts = np.array([[0.0, -radius], [lx + radius, 0.0], [lx, ly + radius], [-radius, ly]])
    on_straight = j % 2 == 0
    x = np.where(on_straight, starts[side, 0] + u * np.cos(heading0), 0.0)
    y = np.where(on_straight, starts[side, 1] + u * np.sin(heading0), 0.0)
    centre = corners[side]
    ang = heading0 - np.pi / 2 + u / radius
    x = np.where(on_straight, x, centre[:, 0] + radius * np.cos(ang))
    y = np.where(on_straight, y, centre[:, 1] + radius * np.sin(ang))
    return x, y, edges


def fourier_at(values, step, s_query, smoothing=T.DEFAULT_SMOOTHING):
    """Trigonometric interpolation of a smoothed periodic signal at s_query [m].

    Wavenumbers above 8 / smoothing are dropped: the Gaussian left less than e^-32 there.
    """
    n = values.size
    coef = np.fft.rfft(values) / n
    k = 2.0 * np.pi * np.fft.rfftfreq(n, step)
    keep = k < 8.0 / smoothing
    weight = np.where(k == 0.0, 1.0, 2.0)[keep]
    return (weight * coef[keep] * np.exp(1j * np.outer(s_query, k[keep]))).real.sum(axis=1)


@pytest.mark.parametrize("tid", list(README_LENGTH))
def test_shipped_centre_and_race_lines_load(tid):
    centre = T.load_track(tid)
    race = T.load_track(tid, line="race")
    # Spline arc length vs the README's polygon length: the spline is longer by O(h^2 kappa^2).
    assert abs(centre.length / README_LENGTH[tid] - 1.0) < 0.005
    assert 0 < centre.length - README_LENGTH[tid] < 2.0
    # Race lines cut corners: the README says shorter; measured 0.5-1.7 % shorter.
    assert 0.003 < 1.0 - race.length / centre.length < 0.03
    for tr in (centre, race):
        assert tr.n == round(tr.length / 1.0)
        assert abs(tr.step - 1.0) < 1e-3 and np.allclose(np.diff(tr.s), tr.step)
        assert np.isfinite(tr.curvature).all() and 1.0 / np.abs(tr.curvature).max() > 5.0
        assert "TUMFTM" in tr.source and "OpenStreetMap" in tr.source
        # The spline passes through the source's first point: s = 0 is the start line.
        xy, _ = T._read_shipped(T.TRACKS[tid].centre_file if tr.line == "centre"
                                else T.TRACKS[tid].race_file)
        assert math.hypot(tr.x[0] - xy[0, 0], tr.y[0] - xy[0, 1]) < 1e-9
    assert centre.width_left is not None and race.width_left is None
    assert race.edges() is None
    assert 2.0 < centre.width_left.min() and centre.width_right.max() < 15.0


def test_names_lines_and_data_folder():
    assert T.load_track("Brands Hatch") is T.load_track("brands-hatch")
    assert T.load_track("COTA").name == "austin" and T.load_track("Red Bull Ring").name == "spielberg"
    assert [i.id for i in T.list_tracks()] == list(README_LENGTH)
    assert T.DATA_DIR.is_absolute() and (T.DATA_DIR / "LICENSE").read_text().startswith(
        "                   GNU LESSER GENERAL PUBLIC LICENSE")
    readme = (T.DATA_DIR / "README.md").read_text()
    assert "OpenStreetMap" in readme and "LGPL-3.0" in readme
    with pytest.raises(ValidationError, match="not shipped; allowed sepang"):
        T.load_track("monza")
    with pytest.raises(ValidationError, match="allowed centre, race"):
        T.load_track("sepang", line="inside")
    with pytest.raises(ValidationError, match=r"step = 0.01 m; allowed \[0.1, 10\] m"):
        T.load_track("sepang", step=0.01)
    with pytest.raises(ValidationError, match="smoothing"):
        T.load_track("sepang", smoothing=float("nan"))
    tr = T.load_track("sepang")
    with pytest.raises(ValueError):
        tr.curvature[0] = 1.0                   # frozen arrays


def test_direction_of_travel_matches_the_circuits():
    # Sepang, Brands Hatch, Spielberg and Silverstone run clockwise, COTA anticlockwise.
    for tid in README_LENGTH:
        tr = T.load_track(tid)
        expected = "anticlockwise" if tid == "austin" else "clockwise"
        assert tr.direction == expected
        # The stations' curvature integrates to the heading change of one lap (measured 3e-4 rad).
        assert np.sum(tr.curvature) * tr.step == pytest.approx(tr.turning, abs=1e-3)
    # Sepang's turn 1 is a right-hander and turn 2 a left-hand hairpin.
    c = T.find_corners(T.load_track("sepang"))
    assert c.curvature[0] < 0 < c.curvature[1]
    assert c.angle[0] < -math.radians(120) and c.angle[1] > math.radians(120)


@pytest.mark.parametrize("radius, points", [(40.0, 60), (100.0, 200), (1000.0, 500)])
def test_circle_curvature_and_length(radius, points):
    x, y = circle(radius, points, phase=0.3)
    tr = T.track_from_csv(csv_text(x, y))
    assert tr.length == pytest.approx(2.0 * np.pi * radius, rel=1e-5)
    np.testing.assert_allclose(tr.curvature, 1.0 / radius, rtol=1e-3)
    np.testing.assert_allclose(np.hypot(tr.x, tr.y), radius, rtol=1e-5)
    assert tr.turning == pytest.approx(2.0 * np.pi)
    wide = T.track_from_xy(x, y, widths_right=np.full(points, 2.0), widths_left=np.full(points, 1.0))
    xl, yl, xr, yr = wide.edges()             # anticlockwise: the left edge is inside
    np.testing.assert_allclose(np.hypot(xl, yl), radius - 1.0, rtol=1e-5)
    np.testing.assert_allclose(np.hypot(xr, yr), radius + 2.0, rtol=1e-5)
    assert tr.corner_count == (1 if radius < 300.0 else 0)   # corners: radius < 300 m
    # Going round the other way: right-hand curvature is negative.
    xr, yr = circle(radius, points, phase=0.3, clockwise=True)
    rev = T.track_from_xy(xr, yr)
    np.testing.assert_allclose(rev.curvature, -1.0 / radius, rtol=1e-3)
    assert rev.direction == "clockwise"


def test_rounded_rectangle_straights_are_straight():
    x, y, edges = rounded_rectangle(300.0, 200.0, 60.0, 2.0)
    tr = T.track_from_xy(x, y)
    assert tr.length == pytest.approx(edges[-1], rel=1e-6)
    # Beyond 5 sigma (25 m) of a tangent point the smoothing leaves < 1e-6 of the corners.
    margin = 5 * T.DEFAULT_SMOOTHING
    straight = np.zeros(tr.n, bool)
    arc = np.zeros(tr.n, bool)
    for j in range(8):
        inside = (tr.s > edges[j] + margin) & (tr.s < edges[j + 1] - margin)
        (straight if j % 2 == 0 else arc)[:] |= inside
    assert straight.sum() > 600 and arc.sum() > 150
    assert np.abs(tr.curvature[straight]).max() < 1e-6
    np.testing.assert_allclose(tr.curvature[arc], 1.0 / 60.0, rtol=1e-3)
    corners = T.find_corners(tr)
    assert corners.apex.size == 4
    with pytest.raises(ValidationError, match="merge_gap = -1 m; allowed a finite number >= 0"):
        T.find_corners(tr, merge_gap=-1)
    # The smoothed tails below 1/300 1/m lie outside the corner runs: 1.3 % of the angle.
    np.testing.assert_allclose(corners.angle, np.pi / 2, rtol=0.02)
    assert np.all(corners.angle < np.pi / 2)


def test_left_turn_positive_right_turn_negative():
    # A left-hand corner on a CCW circuit: curvature > 0 where the heading increases.
    x, y, edges = rounded_rectangle(300.0, 200.0, 60.0, 2.0)
    tr = T.track_from_xy(x, y)
    mid_arc = np.argmin(np.abs(tr.s - 0.5 * (edges[1] + edges[2])))
    assert tr.curvature[mid_arc] > 0 and np.gradient(tr.heading)[mid_arc] > 0
    rev = T.track_from_xy(x[::-1], y[::-1])      # the same loop driven clockwise
    assert rev.curvature.min() == pytest.approx(-tr.curvature.max(), rel=1e-6)
    assert rev.turning == pytest.approx(-2.0 * np.pi)


@pytest.mark.parametrize("tid, roll", [("sepang", 100), ("spielberg", 555)])
def test_curvature_independent_of_start_point(tid, roll):
    base = T.load_track(tid)
    xy, _ = T._read_shipped(T.TRACKS[tid].centre_file)
    moved = np.roll(xy, -roll, axis=0)
    tr = T.track_from_xy(moved[:, 0], moved[:, 1])
    assert tr.length == pytest.approx(base.length, abs=1e-6)
    # Distance of the new start along the base line: nearest station plus the tangent offset.
    i = int(np.argmin(np.hypot(base.x - moved[0, 0], base.y - moved[0, 1])))
    s0 = base.s[i] + ((moved[0, 0] - base.x[i]) * np.cos(base.heading[i])
                      + (moved[0, 1] - base.y[i]) * np.sin(base.heading[i]))
    assert tr.n == base.n                          # same stations, shifted by s0
    k = 2.0 * np.pi * np.fft.rfftfreq(base.n, base.step)
    expected = np.fft.irfft(np.fft.rfft(base.curvature) * np.exp(1j * k * s0), base.n)
    # 1e-4 1/m: 0.15 % of Sepang's hairpin curvature (about 0.07 1/m); measured 3e-5.
    assert np.abs(tr.curvature - expected).max() < 1e-4


@pytest.mark.parametrize("tid, step", [("sepang", 2.0), ("brands-hatch", 2.0), ("sepang", 1.7),
                                       ("spielberg", 3.0)])
def test_curvature_independent_of_station_spacing(tid, step):
    fine = T.load_track(tid, step=1.0)
    other = T.load_track(tid, step=step)
    assert other.length == pytest.approx(fine.length, rel=1e-12)
    assert abs(other.n - fine.length / step) <= 0.5
    expected = fourier_at(fine.curvature, fine.step, other.s)
    # Same tolerance as the start point: 1e-4 1/m (measured <= 5e-5).
    assert np.abs(other.curvature - expected).max() < 1e-4


@settings(max_examples=15, deadline=None)
@given(angle=hst.floats(-np.pi, np.pi), dx=hst.floats(-5e3, 5e3), dy=hst.floats(-5e3, 5e3),
       wobble=hst.floats(0.0, 0.25), lobes=hst.integers(2, 5), radius=hst.floats(60.0, 600.0))
def test_rotation_and_translation_change_nothing(angle, dx, dy, wobble, lobes, radius):
    a = 2.0 * np.pi * np.arange(240) / 240
    r = radius * (1.0 + wobble * np.cos(lobes * a))
    x, y = r * np.cos(a), r * np.sin(a)
    c, s = np.cos(angle), np.sin(angle)
    base = T.track_from_xy(x, y)
    moved = T.track_from_xy(c * x - s * y + dx, s * x + c * y + dy)
    assert moved.length == pytest.approx(base.length, rel=1e-9)
    assert moved.n == base.n
    scale = np.abs(base.curvature).max()
    np.testing.assert_allclose(moved.curvature, base.curvature, atol=1e-7 * scale)
    heading = np.angle(np.exp(1j * (moved.heading - base.heading - angle)))
    np.testing.assert_allclose(heading, 0.0, atol=1e-7)


def _ok_circle():
    return circle(100.0, 200)


def _bad(kind):
    x, y = _ok_circle()
    if kind == "not utf-8":
        return b"x_m,y_m\n\xff\xfe1,2\n"
    if kind == "too large":
        return b"0" * (T.MAX_CSV_BYTES + 1)
    if kind == "too few":
        return csv_text(*circle(100.0, 12))
    if kind == "not a number":
        return csv_text(x, y).replace(repr(float(x[7])), "abc", 1)
    if kind == "non-finite":
        return csv_text(x, y).replace(repr(float(x[7])), "nan", 1)
    if kind == "duplicate":
        return csv_text(np.insert(x, 5, x[5]), np.insert(y, 5, y[5]))
    if kind == "not closed":
        return csv_text(x[:150], y[:150])
    if kind == "uneven":
        keep = np.r_[0:50, 70:200]          # 21 segments' gap: 21 x the median
        return csv_text(x[keep], y[keep])
    if kind == "short closing":             # last point 10 % of a spacing before the first
        return csv_text(np.r_[x, x[0] - 0.1 * (x[0] - x[-1])], np.r_[y, y[0] - 0.1 * (y[0] - y[-1])])
    if kind == "reversed points":
        x, y = x.copy(), y.copy()
        x[[50, 51]], y[[50, 51]] = x[[51, 50]], y[[51, 50]]
        return csv_text(x, y)
    if kind == "tight":                      # out and back 3 m apart: 1.5 m hairpins
        st = np.arange(0.0, 150.0, 1.0)
        th = np.arange(0.0, np.pi, 1.0 / 1.5)
        px = np.r_[st, 150 + 1.5 * np.sin(th), 150 - st, -1.5 * np.sin(th)]
        py = np.r_[0 * st - 1.5, -1.5 * np.cos(th), 0 * st + 1.5, 1.5 * np.cos(th)]
        return csv_text(px, py)
    if kind == "too short":
        return csv_text(*circle(30.0, 60))
    if kind == "too long":
        return csv_text(*circle(6000.0, 400))
    if kind == "degrees":
        return csv_text(*circle(0.01, 100))
    if kind == "no x column":
        return csv_text(x, y, header="lat,lon")
    if kind == "ragged":
        lines = csv_text(x, y).split("\n")
        lines[3] += ",1"
        return "\n".join(lines)
    if kind == "bad width":
        rows = [f"{float(a)!r},{float(b)!r},5,{-1 if i == 3 else 5}"
                for i, (a, b) in enumerate(zip(x, y))]
        return "# x_m,y_m,w_tr_right_m,w_tr_left_m\n" + "\n".join(rows)
    if kind == "semicolons":
        return csv_text(x, y).replace(",", ";")
    if kind == "not text":
        return 12345
    raise AssertionError(kind)


@pytest.mark.parametrize("kind, words", [
    ("not utf-8", "not UTF-8 text"),
    ("too large", f"bytes; allowed at most {4 * 1024 * 1024}"),
    ("too few", "12 points; allowed at least 20"),
    ("not a number", "line 9: 'abc' is not a number"),
    ("non-finite", "line 9: x_m = nan is not a finite number"),
    ("duplicate", "points 5 and 6 are duplicates"),
    ("not closed", "not closed: the last point is 143.6 m from the first"),
    ("uneven", "far from uniform: points 49 and 50 are .* times the median"),
    ("short closing", "the last point \\(200\\) and the first are 0.3141 m apart, 0.1 times"),
    ("reversed points", "reverses direction at point 50"),
    ("tight", "radius of .* m at s = .* after 5 m smoothing; allowed at least 5 m"),
    ("too short", "length 188.4 m is outside 200 to 30000 m"),
    ("too long", "length 3.77e\\+04 m is outside 200 to 30000 m"),
    ("degrees", "must be metres, not degrees"),
    ("no x column", "no column x_m \\(columns found: lat, lon\\)"),
    ("ragged", "line 4 has 3 values; expected 2 \\(x_m, y_m\\)"),
    ("bad width", "w_tr_left_m = -1 m; allowed \\(0, 50\\] m"),
    ("semicolons", "line 2 \\('100.0;0.0'\\) has no comma"),
    ("not text", "must be text or bytes, not int"),
])
def test_bad_files_say_what_is_wrong(kind, words):
    with pytest.raises(ValidationError, match=words) as info:
        T.track_from_csv(_bad(kind))
    assert info.value.field is not None and "\n" not in str(info.value)


def test_csv_forms_accepted():
    x, y = _ok_circle()
    ref = T.track_from_csv(csv_text(x, y))
    for text in (csv_text(x, y, header=""),                          # no header
                 csv_text(x, y, header="# x_m,y_m"),                  # the shipped form
                 "# my lap\n" + csv_text(x, y, header="X_M, Y_M"),    # a comment, any case
                 csv_text(x, y).replace(",", " , "),                  # spaces around commas
                 csv_text(np.r_[x, x[0]], np.r_[y, y[0]]),            # first point repeated at the end
                 ("\ufeff" + csv_text(x, y)).encode()):               # UTF-8 with BOM, as bytes
        tr = T.track_from_csv(text)
        assert tr.length == pytest.approx(ref.length, rel=1e-9)
    swapped = T.track_from_csv("# my lap\n" + csv_text(x, y, header="y_m,x_m"))
    assert swapped.turning == pytest.approx(-2.0 * np.pi)     # columns read by name: mirrored
    shipped = (T.DATA_DIR / "Sepang.csv").read_bytes()
    user = T.track_from_csv(shipped)
    np.testing.assert_allclose(user.curvature, T.load_track("sepang").curvature, atol=1e-12)
    assert user.width_left is not None and user.line == "custom"


def test_corner_counts_against_the_published_numbering():
    # Centre lines: 14, 9, 9, 16, 19 against 15, 9, 10, 18, 20 (docs/model/tracks.md "Corners":
    # a flat kink or a second apex that a circuit numbers is not a separate run of curvature).
    for tid, published in PUBLISHED_CORNERS.items():
        found = T.load_track(tid).corner_count
        assert published - 2 <= found <= published, (tid, found)
        # The race lines straighten kinks and link esses: fewer corners, never more.
        race = T.load_track(tid, line="race").corner_count
        assert published - 6 <= race <= found, (tid, race)


def test_sector_bounds():
    tr = T.load_track("brands-hatch")
    b = T.sector_bounds(tr)
    np.testing.assert_allclose(b, [0.0, tr.length / 3, 2 * tr.length / 3, tr.length])
    assert T.sector_bounds(tr, 1).tolist() == [0.0, tr.length]
    for bad in (0, 21, 2.5, True):
        with pytest.raises(ValidationError, match="allowed a whole number 1 to 20"):
            T.sector_bounds(tr, bad)


def test_cli_lists_tracks_and_checks_files(capsys, tmp_path):
    assert main(["tracks"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [(r["id"], r["line"]) for r in rows] == [(t, line) for t in README_LENGTH
                                                     for line in ("centre", "race")]
    for r in rows:
        assert r["source"] == T.CREDIT
        if r["line"] == "centre":
            assert abs(r["length_m"] / README_LENGTH[r["id"]] - 1) < 0.005 and r["widths"] is True
    good = tmp_path / "loop.csv"
    good.write_text(csv_text(*_ok_circle()))
    assert main(["tracks", "--file", str(good)]) == 0
    (row,) = json.loads(capsys.readouterr().out)
    assert row["id"] == "loop" and row["length_m"] == pytest.approx(628.3, abs=0.05)
    bad = tmp_path / "open.csv"
    bad.write_text(_bad("not closed"))
    assert main(["tracks", "--file", str(bad)]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1 and "open.csv: track is not closed" in err
    assert main(["tracks", "--file", str(tmp_path / "missing.csv")]) == 2
    assert "cannot read track file" in capsys.readouterr().err
