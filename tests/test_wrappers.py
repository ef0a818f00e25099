"""Task cards and wrappers: the hardcore walker's fall reward on a real fall, rescaling, card errors."""

import numpy as np
import pytest

from qdp.errors import ConfigError
from qdp.tasks import get_card, known_tasks, load_card, make_env


def test_fall_reward_replaced_on_a_real_hardcore_fall():
    env = make_env(get_card("bipedal_hardcore"))
    env.reset(seed=0)
    # a fixed action that throws the walker on its back within a few dozen steps
    action = np.array([1.0, -1.0, 1.0, -1.0], dtype=np.float32)
    for _ in range(2000):
        _, reward, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            break
    assert terminated, "the walker should have fallen"
    assert info["fell"] is True
    assert info["reward_raw"] == -100.0
    assert reward == -1.0
    env.close()


def test_ordinary_steps_keep_their_reward():
    env = make_env(get_card("bipedal_hardcore"))
    env.reset(seed=0)
    _, reward, terminated, _, info = env.step(np.zeros(4, dtype=np.float32))
    assert not terminated and reward == info["reward_raw"] and info["fell"] is False


def test_pendulum_actions_rescaled_from_unit_box():
    env = make_env(get_card("pendulum"))
    assert np.all(env.action_space.low == -1) and np.all(env.action_space.high == 1)
    env.reset(seed=0)
    # +1 in normalised units is the full +2 torque: same next state as the raw env with torque 2
    import gymnasium as gym

    raw = gym.make("Pendulum-v1")
    raw.reset(seed=0)
    o1, *_ = env.step(np.array([1.0], dtype=np.float32))
    o2, *_ = raw.step(np.array([2.0], dtype=np.float32))
    assert np.allclose(o1, o2)


def test_every_card_loads_and_has_its_gate():
    assert set(known_tasks()) >= {"pendulum", "lunarlander", "bipedal_hardcore", "walker2d"}
    assert get_card("pendulum").return_gate == -800
    assert get_card("lunarlander").return_gate == 150
    assert get_card("walker2d").return_gate == 2500


def test_unknown_task_lists_known_ones():
    with pytest.raises(ConfigError, match="unknown task 'pendulm'.*pendulum"):
        get_card("pendulm")


def test_card_typo_is_named(tmp_path):
    card = tmp_path / "mytask.yaml"
    card.write_text("id: mytask\nmake: Pendulum-v1\nmax_episode_step: 200\n")
    with pytest.raises(ConfigError, match="unknown key 'max_episode_step'"):
        load_card(card)


def test_any_box_env_is_a_card(tmp_path, monkeypatch):
    (tmp_path / "mountaincar.yaml").write_text(
        "id: mountaincar\nmake: MountainCarContinuous-v0\nmax_episode_steps: 999\nsuccess_threshold: 90\n"
        "return_gate: 50\nexpert_target: 90\nsubexpert_target: 50\n")
    monkeypatch.setenv("QDP_ENVS", str(tmp_path))
    env = make_env(get_card("mountaincar"))
    env.reset(seed=0)
    assert env.step(np.zeros(1, dtype=np.float32))[4]["reward_raw"] is not None


@pytest.mark.parametrize("lines, error", [
    ("subexpert_target: 50\nsubexpert_level: 0.5\n", "exactly one of 'subexpert_target' and 'subexpert_level'"),
    ("", "exactly one of 'subexpert_target' and 'subexpert_level'"),
    ("subexpert_level: 1.5\n", "'subexpert_level' must lie strictly between 0 and 1"),
])
def test_card_needs_one_valid_subexpert_rule(tmp_path, lines, error):
    card = tmp_path / "mytask.yaml"
    card.write_text("id: mytask\nmake: Pendulum-v1\nmax_episode_steps: 200\nsuccess_threshold: -200\n"
                    "return_gate: -500\nexpert_target: -200\n" + lines)
    with pytest.raises(ConfigError, match=error):
        load_card(card)


def test_fall_reward_by_hand_on_a_scripted_env():
    import gymnasium as gym

    from qdp.wrappers import FallReward, RawReward

    class Scripted(gym.Env):
        """Returns the (reward, terminated, truncated) of `steps` in turn."""

        observation_space = gym.spaces.Box(-1, 1, (1,))
        action_space = gym.spaces.Box(-1, 1, (1,))
        steps = [(-100.0, True, False), (-100.0, False, False), (-100.0, False, True), (5.0, True, False),
                 (-99.0, True, False), (-100.0, True, True)]

        def reset(self, seed=None, options=None):
            self.i = 0
            return np.zeros(1, dtype=np.float32), {}

        def step(self, action):
            reward, terminated, truncated = self.steps[self.i]
            self.i += 1
            return np.zeros(1, dtype=np.float32), reward, terminated, truncated, {}

    env = FallReward(RawReward(Scripted()))
    env.reset()
    out = [env.step(np.zeros(1)) for _ in Scripted.steps]
    # only a terminal step with exactly the fall reward is a fall; a truncated-only step or another
    # terminal reward keeps its reward; the raw reward is always the env's
    assert [r for _, r, *_ in out] == [-1.0, -100.0, -100.0, 5.0, -99.0, -1.0]
    assert [info["fell"] for *_, info in out] == [True, False, False, False, False, True]
    assert [info["reward_raw"] for *_, info in out] == [s[0] for s in Scripted.steps]


def test_a_walker_episode_depends_only_on_its_seed_and_actions():
    # gymnasium's BipedalWalker keeps one Box2D world for all its episodes, and the world's history changes later
    # episodes' floats (with these actions, episode 8 of a used env differs from the same episode on a new env);
    # the resume replays one episode on a new env, so make_env gives every episode a new world
    from qdp.engine.rng import reset_seed

    card = get_card("bipedal_hardcore")
    used, rng = make_env(card), np.random.default_rng(1)

    def episode(env, n, actions):
        obs = [env.reset(seed=reset_seed(0, n))[0]]
        for a in actions:
            o, _, terminated, truncated, _ = env.step(a)
            obs.append(o)
            if terminated or truncated:
                break
        return np.array(obs)

    for n in range(10):
        actions = rng.uniform(-1, 1, (200, 4)).astype(np.float32)
        np.testing.assert_array_equal(episode(used, n, actions), episode(make_env(card), n, actions),
                                      err_msg=f"episode {n}")


@pytest.mark.parametrize("attributes", [("world",), ("_destroy",), ()])
def test_fresh_world_refuses_an_env_without_a_box2d_world(attributes):
    import gymnasium as gym

    from qdp.wrappers import FreshWorld

    class NotBox2D(gym.Env):
        observation_space = gym.spaces.Box(-1, 1, (1,))
        action_space = gym.spaces.Box(-1, 1, (1,))

    env = NotBox2D()
    for name in attributes:
        setattr(env, name, None)
    with pytest.raises(TypeError, match=r"FreshWorld needs a gymnasium Box2D env with _destroy\(\) and world, got"):
        FreshWorld(env)


def test_only_an_env_holding_a_box2d_world_gets_a_fresh_one():
    """tasks.make_env wraps an env in FreshWorld where needs_fresh_world says so: a world object from the Box2D
    package (the class's module names it), not just any attribute called `world`, nor None."""
    import gymnasium as gym

    from qdp.wrappers import needs_fresh_world

    class Env(gym.Env):
        observation_space = gym.spaces.Box(-1, 1, (1,))
        action_space = gym.spaces.Box(-1, 1, (1,))

    box2d_world = type("b2World", (), {"__module__": "Box2D.Box2D"})
    for world, fresh in ((box2d_world(), True), (object(), False), (None, False)):
        env = Env()
        env.world = world
        assert needs_fresh_world(env) is fresh, world
    assert needs_fresh_world(Env()) is False  # no world at all
