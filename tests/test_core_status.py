"""soft_sensor_healthy's hold while a second fault stays undecided (after_switch.undecided)."""

from faultmanager.after_switch import N_RELEASE, N_UNKNOWN, undecided
from faultmanager.second_level import UNKNOWN


def _run(codes, compared=True, latched_at=None):
    state, n_unknown, out = 0, 0, []
    for k, code in enumerate(codes):
        n_unknown = n_unknown + 1 if code == UNKNOWN else 0
        state = undecided(state, n_unknown, code, latched_at is not None and k >= latched_at, compared)
        out.append(bool(state))
    return out


def test_set_after_n_unknown_samples_of_class_99_in_a_row():
    held = _run([UNKNOWN] * N_UNKNOWN)
    assert not any(held[:-1]) and held[-1]
    # interrupted before N_UNKNOWN: never set (the fault-free alarms of a load change)
    assert not any(_run(([UNKNOWN] * (N_UNKNOWN - 1) + [0]) * 5))


def test_a_clearing_sample_does_not_release_it_only_a_long_clear_motion_or_a_diagnosis():
    codes = [UNKNOWN] * N_UNKNOWN + ([0] * 300 + [UNKNOWN] * 300) * 10
    assert all(_run(codes)[N_UNKNOWN - 1 :])  # class 99 comes and goes: held throughout
    codes = [UNKNOWN] * N_UNKNOWN + [0] * (N_RELEASE + 10)
    held = _run(codes)
    assert held[N_UNKNOWN + N_RELEASE - 2] and not held[-1]
    assert all(_run(codes, compared=False)[N_UNKNOWN - 1 :])  # at rest nothing compares: held
    held = _run([UNKNOWN] * (N_UNKNOWN + 100) + [4] * 10, latched_at=N_UNKNOWN + 100)
    assert held[N_UNKNOWN + 99] and not any(held[N_UNKNOWN + 100 :])
