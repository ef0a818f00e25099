"""Replay buffers: the shared pointer of B, the per-seed sizes and scratch slot of B_h."""

import torch

from qdp.engine.buffers import AdviceBuffer, ReplayBuffer


def test_replay_buffer_wraps_and_samples_valid_rows():
    buf = ReplayBuffer(2, 3, obs_dim=1, act_dim=1, device=torch.device("cpu"))
    for i in range(5):
        x = torch.tensor([[float(i)], [100.0 + i]])
        buf.add(x, x, x[:, 0], x, torch.zeros(2))
    assert buf.size == 3 and buf.ptr == 2
    obs, *_ = buf.sample(torch.tensor([[0.0, 0.5, 0.999], [0.0, 0.5, 0.999]], dtype=torch.float64))
    assert obs[0, :, 0].tolist() == [3.0, 4.0, 2.0]  # slots 0,1,2 hold steps 3,4,2
    assert obs[1, :, 0].tolist() == [103.0, 104.0, 102.0]


def test_advice_buffer_counts_only_advised_seeds():
    buf = AdviceBuffer(2, 2, obs_dim=1, act_dim=1, device=torch.device("cpu"))
    buf.add(torch.tensor([[1.0], [9.0]]), torch.tensor([[1.0], [9.0]]), torch.tensor([True, False]))
    buf.add(torch.tensor([[2.0], [8.0]]), torch.tensor([[2.0], [8.0]]), torch.tensor([True, True]))
    assert buf.size.tolist() == [2, 1]
    obs, _ = buf.sample(torch.tensor([[0.0, 0.75], [0.0, 0.75]], dtype=torch.float64))
    assert obs[0, :, 0].tolist() == [2.0, 1.0]   # newest first
    assert obs[1, :, 0].tolist() == [8.0, 8.0]   # the 9.0 of step one was never kept
    # full: the oldest pair is overwritten, scratch slot never holds a valid pair
    buf.add(torch.tensor([[3.0], [7.0]]), torch.tensor([[3.0], [7.0]]), torch.tensor([True, False]))
    obs, _ = buf.sample(torch.tensor([[0.0, 0.75], [0.0, 0.75]], dtype=torch.float64))
    assert obs[0, :, 0].tolist() == [3.0, 2.0]


def test_bytes_per_transition_matches_docs_performance():
    # docs/performance.md: Walker2d (obs 17, act 6) stores 4 x (2*17 + 6 + 2) = 168 bytes per transition
    assert ReplayBuffer(1, 1, obs_dim=17, act_dim=6, device=torch.device("cpu")).bytes_per_transition() == 168


def test_replay_sample_clamps_a_draw_of_one_to_the_last_stored_row():
    buffer = ReplayBuffer(2, 8, 1, 1, torch.device("cpu"))
    for i in range(3):
        buffer.add(torch.full((2, 1), float(i)), torch.zeros(2, 1), torch.zeros(2), torch.zeros(2, 1), torch.zeros(2))
    obs, *_ = buffer.sample(torch.ones(2, 1))  # u = 1 (the top of [0, 1) after rounding): row size - 1, not past it
    assert obs.view(-1).tolist() == [2.0, 2.0]


def test_both_buffers_sample_each_seeds_own_rows_of_every_field():
    # the flat index_select equals indexing seed k's rows t[k, idx[k]] in every field, for E = 3 and a full B_h ring
    torch.manual_seed(0)
    cpu = torch.device("cpu")
    buf = ReplayBuffer(3, 50, obs_dim=4, act_dim=2, device=cpu)
    for _ in range(70):
        buf.add(torch.randn(3, 4), torch.randn(3, 2), torch.randn(3), torch.randn(3, 4), torch.rand(3).round())
    u = torch.rand(3, 16, dtype=torch.float64)
    idx = (u * buf.size).long()
    for got, field in zip(buf.sample(u), (buf.obs, buf.act, buf.rew, buf.next_obs, buf.term)):
        assert torch.equal(got, torch.stack([field[k, idx[k]] for k in range(3)]))
    human = AdviceBuffer(3, 5, obs_dim=4, act_dim=2, device=cpu)
    for _ in range(9):
        human.add(torch.randn(3, 4), torch.randn(3, 2), torch.rand(3) < 0.7)
    idx = (human.ptr.unsqueeze(1) - (u * human.size.unsqueeze(1)).long() - 1) % human.slots
    obs, act = human.sample(u)
    assert torch.equal(obs, torch.stack([human.obs[k, idx[k]] for k in range(3)]))
    assert torch.equal(act, torch.stack([human.act[k, idx[k]] for k in range(3)]))
