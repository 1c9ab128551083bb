import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from transfer import FlowDiagram, Hand, InvalidParameter, Measurement, Outcome, next_strategy
from transfer.flow import STRATEGIES, start

HAND = Hand.thesis()
ROUND = {"w_f_mm": 0.0, "w_t_mm": 17.0}  # circle-like bottom: W_f < W_t
FLAT = {"w_f_mm": 20.0, "w_t_mm": 20.0}  # rectangle: W_f >= W_t


def run(h, widths, outcomes):
    flow = FlowDiagram(HAND)
    seq = iter(outcomes)
    trace = flow.run(Measurement(h, **widths), lambda s: Measurement(outcome=next(seq)))
    return [s.strategy for s in trace if s.strategy], trace


def test_block_ii_sliding_then_rolling_for_round_bottom():
    # Sec. 2.3.6: W_f < W_t and sliding failed -> large friction -> rolling
    names, trace = run(32, ROUND, [Outcome.ON_TABLE, Outcome.SUCCESS])
    assert names == ["sliding", "rolling"]
    assert trace[0].block == "II" and trace[-1].done and trace[-1].success


def test_block_ii_sliding_with_rotation_for_flat_bottom():
    names, _ = run(32, FLAT, [Outcome.ON_TABLE, Outcome.SUCCESS])
    assert names == ["sliding", "sliding_rotating"]


def test_block_i_direct_then_rotating_then_block_ii():
    names, trace = run(80, FLAT, [Outcome.ON_TABLE, Outcome.ON_TABLE, Outcome.SUCCESS])
    assert names == ["direct", "direct_rotating", "sliding"]
    assert [s.block for s in trace[:3]] == ["I", "I", "II"]


def test_block_i_round_bottom_goes_straight_to_block_ii():
    names, _ = run(80, ROUND, [Outcome.ON_TABLE, Outcome.SUCCESS])
    assert names == ["direct", "sliding"]


def test_block_iii_in_hand_means_rolling_on_table_means_rotating():
    names, _ = run(5, ROUND, [Outcome.IN_HAND, Outcome.SUCCESS])
    assert names == ["regrasping", "regrasping_rolling"]
    names, _ = run(5, FLAT, [Outcome.ON_TABLE, Outcome.SUCCESS])
    assert names == ["regrasping", "regrasping_rotating"]


def test_block_iii_exhausted_goes_to_block_ii_then_i_then_gives_up():
    names, trace = run(5, ROUND, [Outcome.IN_HAND, Outcome.ON_TABLE, Outcome.ON_TABLE,
                                  Outcome.ON_TABLE, Outcome.ON_TABLE, Outcome.ON_TABLE])
    assert names == ["regrasping", "regrasping_rolling", "regrasping_rotating", "sliding",
                     "rolling", "direct"]
    assert trace[-1].done and trace[-1].success is False
    assert "all applicable strategies failed" in trace[-1].reason


def test_block_ii_exhausted_goes_by_size():
    # d ~ 0.70 >= split 0.57 -> block I; d ~ 0.28 -> block III
    names, _ = run(50, ROUND, [Outcome.ON_TABLE, Outcome.ON_TABLE, Outcome.SUCCESS])
    assert names == ["sliding", "rolling", "direct"]
    names, _ = run(20, ROUND, [Outcome.ON_TABLE, Outcome.ON_TABLE, Outcome.SUCCESS])
    assert names == ["sliding", "rolling", "regrasping"]


def test_pure_function_and_errors():
    s0 = start(HAND)
    step = next_strategy(s0, Measurement(32.0))
    assert step.strategy == "sliding" and s0.tried == ()
    with pytest.raises(InvalidParameter, match="h_object_mm"):
        next_strategy(s0, Measurement())
    flow = FlowDiagram(HAND)
    flow.step(Measurement(32.0))  # no widths measured yet
    with pytest.raises(InvalidParameter, match="W_f and W_t"):
        flow.step(Measurement(outcome=Outcome.ON_TABLE))
    with pytest.raises(InvalidParameter, match="outcome"):
        FlowDiagram(HAND).run(Measurement(32.0, **ROUND), lambda s: Measurement())
    with pytest.raises(InvalidParameter):
        Measurement(h_object_mm=-1.0)


@settings(max_examples=150, deadline=None)
@given(
    h=st.floats(1.0, 150.0),
    w_f=st.floats(0.0, 50.0),
    w_t=st.floats(0.0, 50.0),
    outcomes=st.lists(st.sampled_from([Outcome.ON_TABLE, Outcome.IN_HAND]), min_size=12,
                      max_size=12),
)
def test_always_terminates_never_repeats(h, w_f, w_t, outcomes):
    flow = FlowDiagram(HAND)
    seq = iter(outcomes)
    trace = flow.run(Measurement(h, w_f, w_t), lambda s: Measurement(outcome=next(seq)))
    names = [s.strategy for s in trace if s.strategy]
    assert len(names) == len(set(names)) <= len(STRATEGIES)
    assert trace[-1].done and trace[-1].success is False
    assert all(not s.done for s in trace[:-1])
