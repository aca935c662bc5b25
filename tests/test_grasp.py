"""Power grasp of a cylinder (pipeline.cases.grasp): the equilibrium it finds is checked by virtual work
(finite-difference joint displacements of the point positions, not the solver's moment arms), the contact
points against the circle and the part outlines, ejection, linearity in the actuator force, bad input."""

from dataclasses import replace

import numpy as np
import pytest
import shapely
from numpy.testing import assert_allclose
from scipy.optimize import brentq

from linkfinger.cad import kinematics as kin
from linkfinger.pipeline.cases import contact
from linkfinger.pipeline.cases.grasp import default_grasp_cylinders, power_grasp
from linkfinger.pipeline.config.loader import load_config
from linkfinger.pipeline.continuum.plane import plane_geometry
from linkfinger.pipeline.errors import InputError

CONFIG = load_config()
FRAME_OF = {"proximal": 0, "intermediate": 1, "distal": 2}


def _resting_height(diameter, x):
    """y of a cylinder centred at x that just touches the straight finger."""
    design = CONFIG.design
    return brentq(lambda y: min(contact.gaps(design, p, 0.0, 0.0, (x, y), diameter / 2.0)[0] for p in contact.PARTS),
                  0.0, 200.0, xtol=1e-13)


def _cases():
    """(diameter, centre, expected first two events) covering each way the closing sequence can end."""
    cases = [(d, c, ("intermediate", "distal")) for d, c in default_grasp_cylinders(CONFIG)]
    cases.append((40.0, (54.0, _resting_height(40.0, 54.0) + 0.5), ("distal", "intermediate")))
    cases.append((30.0, (42.0, _resting_height(30.0, 42.0)), ("intermediate", "DIP stroke end")))
    cases.append((40.0, (90.0, 36.0), ("distal", "DIP held")))
    cases.append((60.0, (60.0, 42.0), ("distal", "DIP extension end")))
    return cases


CASES = _cases()


def _virtual_work(result, joint: int, eps: float = 1e-6) -> tuple[float, float]:
    """(work, scale) of every force on the intermediate + distal for a virtual rotation of joint 0 (PIP)
    or 1 (DIP), by central differences of the D-H point positions: strings and loops do -tension x
    d(length), a contact force f.n x d(point), a stop moment M x d(angle)."""
    L = CONFIG.design.linkage
    loads = result.frame_loads()
    th = np.array([result.pose.theta1, result.pose.theta2])
    frames0 = kin.frames(L, *th)
    local = {part: np.linalg.inv(frames0[FRAME_OF[part]]) @ np.array([*point, 0.0, 1.0])
             for part, (point, _) in loads.contact_forces.items()}

    def state(angles):
        pts = kin.points_at_angles(L, *angles)
        lengths = {a + b: float(np.linalg.norm(pts[a] - pts[b])) for a, b in ("CD", "DG", "EF", "FI")}
        frames = kin.frames(L, *angles)
        where = {part: (frames[FRAME_OF[part]] @ q)[:2] for part, q in local.items()}
        return lengths, where

    step = np.zeros(2)
    step[joint] = eps
    (l_plus, p_plus), (l_minus, p_minus) = state(th + step), state(th - step)
    terms = [-loads.string_tensions[k] * (l_plus[k] - l_minus[k]) for k in ("CD", "DG")]
    terms += [-loads.loop_forces[k] * (l_plus[k] - l_minus[k]) for k in ("EF", "FI")]
    terms += [float(np.dot(force, p_plus[part] - p_minus[part])) for part, (_, force) in loads.contact_forces.items()]
    terms.append(loads.stop_moments["PIP" if joint == 0 else "DIP"] * 2.0 * eps)
    return sum(terms), sum(abs(t) for t in terms)


@pytest.mark.parametrize("diameter, centre, sequence", CASES)
def test_equilibrium_by_virtual_work(diameter, centre, sequence):
    result = power_grasp(CONFIG, diameter, centre, 40.0)
    assert result.sequence == sequence
    for joint in (0, 1):
        work, scale = _virtual_work(result, joint)
        assert scale > 0.0
        assert abs(work) <= 1e-8 * scale, (joint, work, scale)
    assert max(abs(v) for v in result.residuals.values()) < 1e-9 * 40.0 * CONFIG.design.linkage.AB


@pytest.mark.parametrize("diameter, centre, sequence", CASES)
def test_contact_points_on_circle_and_outline(diameter, centre, sequence):
    result = power_grasp(CONFIG, diameter, centre, 40.0)
    L = CONFIG.design.linkage
    frames = kin.frames(L, result.pose.theta1, result.pose.theta2)
    touching = [part for part, c in result.contacts.items() if c.touching]
    assert set(sequence) & {"intermediate", "distal"} <= set(touching)
    for part in touching:
        c = result.contacts[part]
        point = np.array(c.point)
        assert abs(np.linalg.norm(point - centre) - diameter / 2.0) < 1e-6
        assert_allclose(c.normal, (point - centre) / np.linalg.norm(point - centre), atol=1e-12)
        local = (np.linalg.inv(frames[FRAME_OF[part]]) @ np.array([*point, 0.0, 1.0]))[:2]
        ring = shapely.LinearRing(plane_geometry(CONFIG.design, part).outer)
        assert ring.distance(shapely.Point(local)) < 1e-9
    # no part of the finger overlaps the cylinder at the final pose
    for part in contact.PARTS:
        local_centre = (np.linalg.inv(frames[FRAME_OF[part]]) @ np.array([*centre, 0.0, 1.0]))[:2]
        outline = shapely.Polygon(plane_geometry(CONFIG.design, part).outer)
        assert outline.exterior.distance(shapely.Point(local_centre)) > diameter / 2.0 - 1e-6
        assert not outline.contains(shapely.Point(local_centre))


def test_cylinder_balance_gives_palm_reaction():
    diameter, centre = default_grasp_cylinders(CONFIG)[1]
    result = power_grasp(CONFIG, diameter, centre, 40.0)
    on_finger = sum((np.array(f) for _, f in result.frame_loads().contact_forces.values()), np.zeros(2))
    assert_allclose(result.palm_reaction, on_finger, atol=1e-12)  # palm + finger contacts: no net force on it


def test_weak_actuator_against_rubber_loops_ejects_distal():
    diameter, centre = default_grasp_cylinders(CONFIG)[2]
    result = power_grasp(CONFIG, diameter, centre, 1.0)
    assert "distal" in result.ejected
    assert result.contacts["distal"].force < 0.0
    assert result.to_dict()["contacts"]["distal"]["ejected"]


def test_contact_forces_proportional_to_actuator_without_rubber():
    config = replace(CONFIG, loads=replace(CONFIG.loads, rubber_N=0.0, rubber_stiffness=0.0))
    for diameter, centre, _ in CASES[:4]:
        one, two = (power_grasp(config, diameter, centre, f) for f in (20.0, 40.0))
        f1 = [c.force for c in one.contacts.values()]
        f2 = [c.force for c in two.contacts.values()]
        assert any(abs(f) > 1.0 for f in f1)
        assert_allclose(f2, 2.0 * np.array(f1), rtol=1e-12, atol=1e-12)
        assert (one.pose.CD, one.pose.DG) == (two.pose.CD, two.pose.DG)


@pytest.mark.parametrize("diameter, centre, match", [
    (-5.0, (60.0, 30.0), r"grasp diameter = -5 mm: must be > 0"),
    (30.0, (20.0, 0.0), r"grasp centre = \(20, 0\) mm: the 30 mm cylinder overlaps the proximal"),
    (30.0, (60.0, 10.0), r"grasp centre = \(60, 10\) mm: .* overlaps the intermediate"),
    (30.0, (-80.0, 60.0), r"grasp centre = \(-80, 60\) mm: .* never touched"),
    (30.0, (1.0, float("nan")), r"grasp centre = .*finite"),
])
def test_bad_input(diameter, centre, match):
    with pytest.raises(InputError, match=match):
        power_grasp(CONFIG, diameter, centre, 40.0)


def test_a_finger_too_large_for_the_default_grasp_is_told_so():
    """The cylinder is lowered from above every lug and the fingertip pad: with K 250 mm palmar of J it
    had started inside the pad (no sign change for the touch search, a ValueError traceback); now no
    placement is found and the error says so, naming the diameter."""
    from linkfinger.pipeline.errors import InputError

    config = load_config(overrides=["linkage.JK=250"])
    with pytest.raises(InputError, match="grasp diameter = 40 mm: no default placement"):
        default_grasp_cylinders(config, (40.0,))
