"""The two stop rules on constructed states (no engine): every outcome label of the atomistic StopRule and every
branch of the wall-impact SettleRule is reached by a case built by hand."""
import numpy as np
import pytest

from multiscale.atomistic.collision import StopRule, collide
from multiscale.contact import sticking_velocity
from multiscale.errors import ParameterError
from multiscale.mesoscale import generate, throw
from multiscale.mesoscale.contact_law import contact_from
from multiscale.mesoscale.settle import REST_SPEED, WINDOW, SettleRule
from multiscale.mesoscale.state import SphereState

# ---------------------------------------------------------------- atomistic: bounce, stick, shatter, undecided


def _rule():
    # window 1 tau at dt 0.005 sampled every 20 steps: 10 samples
    return StopRule(velocity=1.0, window=1.0, stick_speed=0.02, dt=0.005, sample_every=20)


def _feed(rule, inter, v_rel, spread):
    """Call the rule as the NVE loop does: once per check with every sample so far."""
    verdict = None
    for k in range(1, len(inter) + 1):
        verdict = rule(np.array(inter[:k]), np.array(v_rel[:k]), np.array(spread[:k]))
        if verdict:
            return verdict[0]
    return verdict


def test_bounce_needs_two_checks_apart_while_receding():
    assert _feed(_rule(), [0, 1, 1, 0], [-1, -0.5, 0.4, 0.5], [1, 1, 1, 1]) is None  # one check apart only
    assert _feed(_rule(), [0, 1, 1, 0, 0], [-1, -0.5, 0.4, 0.5, 0.5], [1] * 5) == "bounce"


def test_shatter_is_loss_of_contact_without_receding_and_a_spread_particle():
    assert _feed(_rule(), [0, 1, 1, 0, 0], [-1, -0.5, -0.1, -0.1, -0.1], [1, 1, 1.5, 2.5, 3.0]) == "shatter"
    assert _feed(_rule(), [0, 1, 1, 0, 0], [-1, -0.5, -0.1, -0.1, -0.1], [1, 1, 1.1, 1.2, 1.3]) is None


def test_stick_is_a_full_window_in_contact_with_a_slow_mean_approach():
    jitter = 0.05 * np.array([1, -1] * 5)  # thermal jitter cancels in the window mean
    assert _feed(_rule(), [1.0] * 10, list(jitter), [1] * 10) == "stick"
    assert _feed(_rule(), [1.0] * 9, list(jitter[:9]), [1] * 9) is None  # not yet a whole window
    assert _feed(_rule(), [1.0] * 10, list(jitter + 0.05), [1] * 10) is None  # still approaching: 0.05 > 0.02 v


def test_a_run_that_never_settles_stays_undecided():
    """What collide() reports as ``undecided`` at max_time: the rule never decides."""
    assert _feed(_rule(), [0.0] * 20, [-1.0] * 20, [1] * 20) is None


# ---------------------------------------------------------------- wall impacts


@pytest.fixture
def law():
    return contact_from(None)  # the report regime, damping 50, friction 0.5


def _settle(law, radii, adhesive=True, v0=1.0):
    material, contact = law
    return SettleRule(material, contact, np.asarray(radii, dtype=float), v0, adhesive, max_time=1e3)


def _state(rule, x, v, t=10.0):
    x, v = np.asarray(x, dtype=float), np.asarray(v, dtype=float)
    return rule.classify(SphereState(x, v, np.zeros_like(v), t))


def test_a_sphere_at_rest_on_the_wall_rests_and_the_window_ends_the_run(law):
    rule = _settle(law, [0.5])
    state = _state(rule, [[0, 0, 0.5]], [[0, 0, 0]])
    assert state.settled and state.ejected == () and state.on_wall == 1
    answers = [rule.update(SphereState(np.array([[0, 0, 0.5]]), np.zeros((1, 3)), np.zeros((1, 3)), t))
               for t in range(WINDOW)]
    assert answers == [False] * (WINDOW - 1) + [True]


def test_receding_is_leaving_and_approaching_fast_is_not_settled(law):
    rule = _settle(law, [0.5])
    up = _state(rule, [[0, 0, 5.0]], [[0, 0, 0.3]])
    assert up.settled and up.ejected == (1,) and up.on_wall == 0
    down = _state(rule, [[0, 0, 5.0]], [[0, 0, -0.5]])
    assert not down.settled


def test_slow_landing_on_an_adhesive_wall_counts_as_on_it_only_below_the_sticking_speed(law):
    material, _ = law
    v_s = sticking_velocity(material.wall_contact())
    rule = _settle(law, [0.5])
    slow = _state(rule, [[0, 0, 3.0]], [[0, 0, -0.5 * REST_SPEED]])  # 0.025 << V_s(wall) = 0.73
    assert slow.settled and slow.on_wall == 1 and v_s > 0.5 * REST_SPEED
    fast_rule = _settle(law, [0.5], v0=100.0)  # rest speed 5 > V_s: drifting at 2 is not a landing
    assert not _state(fast_rule, [[0, 0, 3.0]], [[0, 0, -2.0]]).settled


def test_a_monomer_drifting_back_onto_a_wall_without_adhesion_will_bounce_off_and_counts_as_leaving(law):
    rule = _settle(law, [0.5], adhesive=False)
    state = _state(rule, [[0, 0, 3.0]], [[0, 0, -0.5 * REST_SPEED]])
    assert state.settled and state.ejected == (1,) and state.on_wall == 0
    adhesive = _state(_settle(law, [0.5]), [[0, 0, 3.0]], [[0, 0, -0.5 * REST_SPEED]])
    assert adhesive.ejected == () and adhesive.on_wall == 1  # the same drift lands on an adhesive wall


def test_two_fragments_settle_unless_on_course_to_meet(law):
    rule = _settle(law, [0.5, 0.5])
    apart = _state(rule, [[0, 0, 0.5], [0, 0, 10.0]], [[0, 0, 0], [0, 0, 0.5]])
    assert apart.settled and apart.ejected == (1,) and apart.on_wall == 1 and apart.fragments.n_fragments == 2
    # a fast one behind a slow one, both receding: it catches up within twice the elapsed time
    chase = _state(rule, [[0, 0, 5.0], [0, 0, 10.0]], [[0, 0, 1.0], [0, 0, 0.1]], t=10.0)
    assert not chase.settled
    # the same pair seen early: the horizon (2 t = 2) is too short for them to meet (5.5 d closing at 0.9)
    assert _state(rule, [[0, 0, 5.0], [0, 0, 10.0]], [[0, 0, 1.0], [0, 0, 0.1]], t=1.0).settled


def test_an_unsettled_check_restarts_the_window(law):
    rule = _settle(law, [0.5])
    x, w = np.array([[0, 0, 5.0]]), np.zeros((1, 3))
    up, down = np.array([[0, 0, 0.3]]), np.array([[0, 0, -0.5]])
    answers = [rule.update(SphereState(x, v, w, 10.0)) for v in (up, down, up, up, up)]
    assert answers == [False, False, False, False, True] and WINDOW == 3


class _FirstContact(StopRule):
    """A rule of one's own: the run ends at the first check in contact (called 'stick' here)."""

    def __call__(self, inter, v_rel, spread):
        verdict = super().__call__(inter, v_rel, spread)
        return verdict or (("stick", "first contact") if (inter > 0).any() else None)


def test_collide_takes_a_stop_rule_of_ones_own(small_hot_pair):
    rule = _FirstContact(0.8, 10.0, 0.02, 0.005, 20)
    res = collide(small_hot_pair, 0.8, stop_rule=rule)
    assert res.outcome == "stick" and res.stop_reason == "first contact" and rule.touched
    full = collide(small_hot_pair, 0.8)
    assert full.outcome == "bounce" and res.stop_time < full.stop_time
    with pytest.raises(ParameterError, match="stop_rule"):
        collide(small_hot_pair, 0.5, stop_rule=rule)  # made for another speed


class _FirstCheck(SettleRule):
    """A settle rule of one's own: the run ends at the first check, whatever the state."""

    def update(self, state):
        super().update(state)
        return True


def test_throw_takes_a_settle_rule_of_ones_own(law):
    material, contact = law
    one = generate(1, seed=1)
    res = throw(one, material, contact, 1.0, settle_rule=_FirstCheck)
    full = throw(one, material, contact, 1.0)
    assert res.settled and res.stop_time < full.stop_time
    with pytest.raises(ParameterError, match="settle_rule"):
        throw(one, material, contact, 1.0, settle_rule=object)


def test_the_quick_unsettled_test_never_refuses_a_settled_state(law):
    """surely_unsettled (mean approach faster than the rest speed) is a sufficient condition of failing the full
    test: at the boundary, fragments all drifting at a hair under rest_speed v0 towards the wall are settled and
    not refused; a hair over, both tests refuse."""
    rng = np.random.default_rng(3)
    x = np.column_stack([rng.uniform(0, 20, 120), rng.uniform(0, 20, 120), rng.uniform(0.5, 8, 120)])
    for adhesive in (True, False):
        rule = _settle(law, np.full(120, 0.5), adhesive=adhesive)
        for drift, settled in ((-REST_SPEED * (1 - 1e-8), True), (-REST_SPEED * (1 + 1e-6), False)):
            state = SphereState(x, np.tile([0.0, 0.0, drift], (120, 1)), np.zeros((120, 3)), 10.0)
            assert rule.classify(state).settled is settled and rule.surely_unsettled(state) is not settled
    # random states: whenever the quick test refuses, so does the full one (and it does refuse some)
    rule, refused = _settle(law, np.full(120, 0.5), adhesive=False), 0
    for k in range(200):
        v = rng.normal(0.0, 0.05, (120, 3)) + [0.0, 0.0, rng.uniform(-0.2, 0.1)]
        state = SphereState(x, v, rng.normal(0.0, 0.05, (120, 3)), 10.0)
        if rule.surely_unsettled(state):
            refused += 1
            assert not rule.classify(state).settled, k
    assert 20 < refused < 200


class _FullTestOnly(SettleRule):
    """The settle rule without its quick test: every check finds the fragments (the rule as it was)."""
    quick = 0

    def surely_unsettled(self, state):
        _FullTestOnly.quick += super().surely_unsettled(state)
        return False


def test_the_quick_test_leaves_a_throw_unchanged(law):
    material, contact = law
    cluster = generate(120, 2.05, 1.3, "pca", seed=2)
    fast = throw(cluster, material, contact, 0.3, wall_adhesion=False)
    full = throw(cluster, material, contact, 0.3, wall_adhesion=False, settle_rule=_FullTestOnly)
    assert _FullTestOnly.quick > 10  # checks the quick test would have decided
    for key in ("outcome", "fragment_sizes", "ejected_sizes", "stop_time", "steps", "stop_reason", "kinetic_after"):
        assert getattr(fast, key) == getattr(full, key), key
