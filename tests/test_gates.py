"""The query rules on hand-written sequences (paper eq. 6-8, docs/method.md §4)."""

import math

import torch

from qdp.engine.advice import gates

INF = float("inf")


def run_sequence(values, length=3, prefill=0, r_episode=math.nan, threshold=0.0):
    """Feed a 1-seed sequence of I(s) through the QDP rule; return the ask decisions."""
    queue = gates.empty_queue(1, length, prefill)
    asks = []
    for v in values:
        ask, queue = gates.qdp_query(torch.tensor([v]), queue, torch.tensor([r_episode]), threshold)
        asks.append(bool(ask))
    return asks, queue


def test_queue_read_before_push_and_window():
    # window 3: max of the previous three values (empty queue blocks nothing)
    values = [1.0, 0.5, 2.0, 2.0, 0.1, 0.2, 0.3, 1.5]
    asks, queue = run_sequence(values, length=3)
    # 1.0 > max([])  ; 0.5 > 1 no ; 2 > 1 ; 2 > 2 no (strict) ; 0.1 no ; 0.2 > max(2,2,.1) no ;
    # 0.3 > max(2,.1,.2) no ; 1.5 > max(.1,.2,.3) yes
    assert asks == [True, False, True, False, False, False, False, True]
    assert torch.allclose(queue, torch.tensor([[0.2, 0.3, 1.5]]))


def test_window_of_fifteen_forgets_the_sixteenth_value_back():
    values = [10.0] + [0.0] * 14 + [1.0, 1.0]
    asks, _ = run_sequence(values, length=15)
    # the 16th value (1.0) still sees 10.0 in a window of 15; the 17th does not (10 has left)
    assert asks[15] is False
    assert asks[16] is False  # 1.0 > max(0 x 13, 1.0) is False: the previous 1.0 is in the window
    asks, _ = run_sequence([10.0] + [0.0] * 15 + [1.0], length=15)
    assert asks[-1] is True


def test_prefilled_zeros_block_negative_disagreement():
    asks, _ = run_sequence([-0.5, 0.25], length=15, prefill=10)
    assert asks == [False, True]
    asks, _ = run_sequence([-0.5], length=15, prefill=0)
    assert asks == [True]  # an empty queue blocks nothing


def test_return_gate_closes_the_rule():
    asks, _ = run_sequence([1.0, 2.0], r_episode=-100.0, threshold=-800.0)
    assert asks == [False, False]
    asks, _ = run_sequence([1.0, 2.0], r_episode=-900.0, threshold=-800.0)
    assert asks == [True, True]


def test_return_gate_open_before_first_episode():
    assert gates.return_gate(torch.tensor([math.nan, 10.0, -10.0]), 0.0).tolist() == [True, False, True]


def test_disagreement_signed_and_absolute():
    q = torch.tensor([[1.0, 3.0], [5.0, 2.0]])
    assert gates.disagreement(q).tolist() == [-2.0, 3.0]
    assert gates.disagreement(q, absolute=True).tolist() == [2.0, 3.0]


def test_seeds_are_independent_in_one_batch():
    queue = gates.empty_queue(2, 2)
    r = torch.tensor([math.nan, math.nan])
    ask, queue = gates.qdp_query(torch.tensor([1.0, -1.0]), queue, r, 0.0)
    ask, queue = gates.qdp_query(torch.tensor([0.5, 0.0]), queue, r, 0.0)
    assert ask.tolist() == [False, True]


def test_bernoulli_gate_rate():
    g = torch.Generator().manual_seed(0)
    u = torch.rand(200_000, generator=g)
    ask = gates.bernoulli_query(u, 0.2, torch.full((200_000,), math.nan), 0.0)
    assert abs(ask.float().mean().item() - 0.2) < 0.005
    closed = gates.bernoulli_query(u, 0.2, torch.full((200_000,), 1.0), 0.0)
    assert not closed.any()


def test_return_average_ema_and_last():
    r = math.nan
    r = gates.update_return_average(r, -1000.0, "ema", 0.9)
    assert r == -1000.0  # the first completed episode starts the average
    r = gates.update_return_average(r, 0.0, "ema", 0.9)
    assert math.isclose(r, -900.0)
    assert gates.update_return_average(-900.0, 5.0, "last", 0.9) == 5.0


def test_edges_of_the_return_gate_and_of_the_bernoulli_draw():
    # R_episode equal to I_R closes the gate (eq. 8 asks for R_episode < I_R); a draw equal to p does not ask
    assert gates.return_gate(torch.tensor([-800.0, -800.5]), -800.0).tolist() == [False, True]
    open_ = torch.full((3,), math.nan)
    assert gates.bernoulli_query(torch.tensor([0.25, 0.2499, 0.0]), 0.25, open_, 0.0).tolist() == [False, True, True]


def test_return_average_weights_both_terms():
    # 0.9 * -1000 + 0.1 * 200 = -880 (a nonzero new return: its term counts)
    assert math.isclose(gates.update_return_average(-1000.0, 200.0, "ema", 0.9), -880.0)
    assert math.isclose(gates.update_return_average(-1000.0, 200.0, "ema", 0.5), -400.0)


def test_empty_queue_by_hand():
    queue = gates.empty_queue(2, 4, prefill=1)
    assert queue.tolist() == [[-INF, -INF, -INF, 0.0]] * 2 and queue.dtype == torch.float32
    assert gates.empty_queue(1, 3).tolist() == [[-INF, -INF, -INF]]
    assert gates.empty_queue(1, 3, prefill=3).tolist() == [[0.0, 0.0, 0.0]]
