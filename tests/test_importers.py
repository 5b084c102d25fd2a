"""CASPR and WireX importers: every bundled file loads with sane geometry, the values read
match the XML (checked with an independent parse), the m > 6 robots run the force paths,
and hostile / malformed files are rejected with RobotFileError without fetching anything."""

from __future__ import annotations

import math
import threading
import time
import xml.etree.ElementTree as ET
from http.server import BaseHTTPRequestHandler, HTTPServer
from pathlib import Path

import numpy as np
import pytest

import parakin as pk
from parakin.errors import RobotFileError
from parakin.io.caspr import caspr_pose
from parakin.io.examples import DATA as EXAMPLES_DATA
from parakin.io.examples import DATA as EXAMPLES_DATA
from reference.kinematics import cable_ik, rotation_zyx

DATA = EXAMPLES_DATA  # the robot files bundled with the package (parakin/data)
CASPR = sorted(p for p in (DATA / "caspr").iterdir() if p.is_dir())
WIREX = sorted((DATA / "wirex").glob("*.wcrfx"))
PLANAR = {"2DIPAnema2.wcrfx"}  # 4 cables: parakin analyses spatial robots with m >= 6


def _strip_doctype(path):
    text = Path(path).read_text()
    return ET.fromstring("\n".join(l for l in text.splitlines() if not l.startswith("<!DOCTYPE")).encode())


def _sane(cr):
    L = cr.ik(cr.home)
    span = np.ptp(cr.base, axis=0).max() + 2 * np.abs(cr.platform).max()
    assert np.all(np.isfinite(L)) and np.all(L > 0) and np.all(L <= span * 1.01)
    np.testing.assert_allclose(L, cable_ik(cr.base, cr.platform, cr.home)[0], rtol=1e-12)


def test_bundled_file_lists():
    assert {p.name for p in CASPR} == {"FAST", "IPAnema_2", "CoGiRo"}
    assert len(WIREX) == 16


@pytest.mark.parametrize("folder", CASPR, ids=lambda p: p.name)
def test_caspr_loads_every_form(folder):
    cr = pk.load_robot(folder)
    for f in (folder / f"{folder.name}_cables.xml", folder / f"{folder.name}_bodies.xml"):
        other = pk.load_robot(f)
        np.testing.assert_array_equal(other.base, cr.base)
    # independent parse of the XML (DOCTYPE removed) for the values read
    croot = _strip_doctype(folder / f"{folder.name}_cables.xml")
    cset = [s for s in croot.findall("cable_set") if s.get("id") == croot.get("default_cable_set")][0]
    cables = cset.findall("cable_ideal")
    assert cr.n_cables == len(cables)
    for i, c in enumerate(cables):
        locs = {a.findtext("link").strip(): [float(v) for v in a.findtext("location").split()]
                for a in c.find("attachments")}
        np.testing.assert_array_equal(cr.base[i], locs["0"])
        np.testing.assert_array_equal(cr.platform[i], locs["1"])
        assert cr.f_min[i] == float(c.find("properties").findtext("force_min"))
        assert cr.f_max[i] == float(c.find("properties").findtext("force_max"))
    broot = _strip_doctype(folder / f"{folder.name}_bodies.xml")
    link = broot.find("links").find("link_rigid")
    assert cr.mass == float(link.find("physical").findtext("mass"))
    np.testing.assert_array_equal(cr.com, [float(v) for v in link.find("physical").findtext("com_location").split()])
    q0 = [float(v) for v in link.find("joint").get("q_initial").split()]
    np.testing.assert_array_equal(cr.home[:3], q0[:3])
    assert np.all(cr.cable_mass == 0) and cr.ea is None
    _sane(cr)


def test_caspr_euler_xyz_conversion():
    rng = np.random.default_rng(0)
    for _ in range(50):
        q = np.r_[rng.normal(size=3), rng.uniform(-1.4, 1.4, 3)]
        pose = caspr_pose(q)
        a, b, c = q[3:]
        Rx = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
        Ry = np.array([[np.cos(b), 0, np.sin(b)], [0, 1, 0], [-np.sin(b), 0, np.cos(b)]])
        Rz = np.array([[np.cos(c), -np.sin(c), 0], [np.sin(c), np.cos(c), 0], [0, 0, 1]])
        np.testing.assert_allclose(rotation_zyx(*pose[3:]), Rx @ Ry @ Rz, atol=1e-12)
        np.testing.assert_array_equal(pose[:3], q[:3])


@pytest.mark.parametrize("path", WIREX, ids=lambda p: p.name)
def test_wirex_loads(path):
    if path.name in PLANAR:
        with pytest.raises(RobotFileError, match="at least 6 chains"):
            pk.load_robot(path)
        return
    cr = pk.load_robot(path)
    root = ET.parse(path).getroot()  # these files carry no DOCTYPE
    chains = root.find("robot").find("geometry").findall("chain")
    assert cr.n_cables == len(chains)
    for i, ch in enumerate(chains):
        np.testing.assert_array_equal(cr.base[i], [float(ch.find("base").get(k)) for k in "xyz"])
        np.testing.assert_array_equal(cr.platform[i], [float(ch.find("platform").get(k)) for k in "xyz"])
    pl = root.find("robot").find("platform")
    assert cr.mass == float(pl.get("mass"))
    cab = root.find("cable")
    if cab is None:  # no cable element: massless, inextensible
        assert np.all(cr.cable_mass == 0) and cr.ea is None
    elif cab.get("elasticity"):
        E, r = float(cab.get("elasticity")), float(cab.get("radius"))
        np.testing.assert_allclose(cr.ea, E * math.pi * r * r, rtol=1e-15)
        np.testing.assert_array_equal(cr.cable_mass, float(cab.get("weight")))
    else:
        assert cr.ea is None
    assert np.all(cr.f_max > 0) and np.all(cr.f_min >= 0)
    _sane(cr)


def test_wirex_cogiro_values():
    cr = pk.load_robot(DATA / "wirex" / "CoGiRo.wcrfx")
    assert cr.n_cables == 8 and cr.mass == 25.0
    np.testing.assert_array_equal(cr.com, [0.0, 1.0, 0.2])
    np.testing.assert_allclose(cr.ea, 110e9 * math.pi * 0.006**2)  # E π r² = 12.44 kN
    np.testing.assert_array_equal(cr.f_max, 720.0)  # the IPAnema winch limit
    np.testing.assert_array_equal(cr.cable_mass, 0.023)


@pytest.mark.parametrize("which", [DATA / "caspr" / "IPAnema_2", DATA / "caspr" / "CoGiRo",
                                   DATA / "wirex" / "CoGiRo.wcrfx"], ids=lambda p: p.name)
def test_eight_cable_force_paths(which):
    cr = pk.load_robot(which)
    assert cr.n_cables == 8
    r = cr.force_feasibility(cr.home)
    assert r.method in ("nnls", "bvls") and np.isnan(r.margin)
    td = cr.tension_distribution(cr.home)
    J = cr.jacobian(cr.home)
    w = pk.forces.gravity_wrench(cr, cr.home)
    from scipy.optimize import linprog

    lp = linprog(np.zeros(8), A_eq=J.T, b_eq=w, bounds=list(zip(cr.f_min, cr.f_max)), method="highs")
    assert td.success == (lp.status == 0) == r.feasible
    if td.success:
        np.testing.assert_allclose(J.T @ td.tensions, w, atol=1e-7 * (np.abs(w).max() + cr.f_max.max()))
        s = cr.capacity_margin(cr.home, w, w)
        assert s > 0


# ---------------------------------------------------------------------------------------
# hostile and malformed files
# ---------------------------------------------------------------------------------------


class _Counter(BaseHTTPRequestHandler):
    hits = 0

    def do_GET(self):  # noqa: N802
        type(self).hits += 1
        self.send_response(200)
        self.end_headers()
        self.wfile.write(b"<!ENTITY x 'pwned'>")

    def log_message(self, *a):
        pass


@pytest.fixture
def http_server():
    srv = HTTPServer(("127.0.0.1", 0), _Counter)
    th = threading.Thread(target=srv.serve_forever, daemon=True)
    th.start()
    _Counter.hits = 0
    yield f"http://127.0.0.1:{srv.server_address[1]}/"
    srv.shutdown()


def test_external_entity_rejected_and_never_fetched(tmp_path, http_server):
    secret = tmp_path / "secret.txt"
    secret.write_text("0 0 0")
    docs = {
        "file_cables.xml": f'<?xml version="1.0"?><!DOCTYPE cables [<!ENTITY xxe SYSTEM "file://{secret}">]>'
                           '<cables><cable_set id="a">&xxe;</cable_set></cables>',
        "http_cables.xml": f'<?xml version="1.0"?><!DOCTYPE cables [<!ENTITY xxe SYSTEM "{http_server}e">]>'
                           '<cables>&xxe;</cables>',
        "param_cables.xml": f'<?xml version="1.0"?><!DOCTYPE cables [<!ENTITY % p SYSTEM "{http_server}p"> %p;]>'
                            '<cables/>',
        "dtd_cables.xml": f'<?xml version="1.0"?><!DOCTYPE cables SYSTEM "{http_server}d.dtd"><cables>&x;</cables>',
    }
    for name, text in docs.items():
        p = tmp_path / name
        p.write_text(text)
        (tmp_path / name.replace("_cables", "_bodies")).write_text(
            (DATA / "caspr" / "IPAnema_2" / "IPAnema_2_bodies.xml").read_text())
        with pytest.raises(RobotFileError) as ei:
            pk.load_robot(p)
        assert str(p.name) in str(ei.value) or str(p) in str(ei.value)
    assert _Counter.hits == 0


def test_billion_laughs_rejected_quickly(tmp_path):
    ents = ['<!ENTITY lol0 "lol">'] + [f'<!ENTITY lol{i} "{("&lol" + str(i - 1) + ";") * 10}">' for i in range(1, 10)]
    text = '<?xml version="1.0"?><!DOCTYPE models [' + "".join(ents) + ']><models><robot name="&lol9;"/></models>'
    p = tmp_path / "bomb.wcrfx"
    p.write_text(text)
    t0 = time.perf_counter()
    with pytest.raises(RobotFileError, match="entity"):
        pk.load_robot(p)
    assert time.perf_counter() - t0 < 1.0


def _wirex_variant(tmp_path, old, new, name="v.wcrfx"):
    text = (DATA / "wirex" / "CoGiRo.wcrfx").read_text()
    assert old in text
    p = tmp_path / name
    p.write_text(text.replace(old, new, 1))
    return p


def test_malformed_files_name_the_problem(tmp_path):
    cases = [
        (_wirex_variant(tmp_path, 'mass="25.000000"', 'mass="heavy"', "a.wcrfx"), "mass"),
        (_wirex_variant(tmp_path, 'x="-7.175000"', 'x="nan"', "b.wcrfx"), "chain"),
        (_wirex_variant(tmp_path, "</models>", "", "c.wcrfx"), "malformed XML"),
        (_wirex_variant(tmp_path, 'mass="25.000000"', 'mass="-3"', "d.wcrfx"), "mass"),
    ]
    for p, what in cases:
        with pytest.raises(RobotFileError, match=what) as ei:
            pk.load_robot(p)
        assert p.name in str(ei.value)
    # CASPR: missing partner file, wrong joint type, missing attachment
    src = DATA / "caspr" / "IPAnema_2"
    lone = tmp_path / "lone_cables.xml"
    lone.write_text((src / "IPAnema_2_cables.xml").read_text())
    with pytest.raises(RobotFileError, match="lone_bodies.xml"):
        pk.load_robot(lone)
    (tmp_path / "j_cables.xml").write_text((src / "IPAnema_2_cables.xml").read_text())
    (tmp_path / "j_bodies.xml").write_text((src / "IPAnema_2_bodies.xml").read_text().replace(
        "SPATIAL_EULER_XYZ", "REVOLUTE_Z"))
    with pytest.raises(RobotFileError, match="joint@type"):
        pk.load_robot(tmp_path / "j_cables.xml")
    (tmp_path / "k_cables.xml").write_text((src / "IPAnema_2_cables.xml").read_text().replace(
        "<link>1</link>", "<link>2</link>", 1))
    (tmp_path / "k_bodies.xml").write_text((src / "IPAnema_2_bodies.xml").read_text())
    with pytest.raises(RobotFileError, match="attachments"):
        pk.load_robot(tmp_path / "k_bodies.xml")
    with pytest.raises(RobotFileError):
        pk.load_robot(tmp_path)  # folder with several models
    (tmp_path / "x.urdf").write_text("<robot/>")
    with pytest.raises(RobotFileError, match="unsupported"):
        pk.load_robot(tmp_path / "x.urdf")
