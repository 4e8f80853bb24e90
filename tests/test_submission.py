"""The worked submission of the docs (docs/submit.md): a policy trained outside the project with
plain Stable-Baselines3 on ``uavnav_mj/Train-v0``, submitted through the protocol; its card
validates and it appears on the leaderboard."""

import dataclasses
from types import MappingProxyType

import gymnasium as gym
import pytest

pytest.importorskip("stable_baselines3")

import uavnav_mj  # noqa: E402,F401  (registers the ids)
from uavnav_mj.eval import cards, leaderboard  # noqa: E402
from uavnav_mj.eval.protocol import V1  # noqa: E402

TINY = dataclasses.replace(V1, version="uavnav-bench test", quick_episodes=1,
                           conditions=MappingProxyType({"nominal": MappingProxyType({})}))


def test_an_outside_sb3_policy_goes_through_the_protocol_onto_the_leaderboard(tmp_path, monkeypatch):
    from stable_baselines3 import TD3

    from uavnav_mj.eval.protocol import PROTOCOLS

    monkeypatch.setitem(PROTOCOLS, "test", TINY)  # the test's short protocol, known for the run
    env = gym.make("uavnav_mj/Train-v0")
    model = TD3("MlpPolicy", env, learning_starts=500, train_freq=100, gradient_steps=50, seed=0, verbose=0,
                policy_kwargs={"net_arch": [64, 64]})
    model.learn(total_timesteps=2000)
    zip_path = tmp_path / "my_td3.zip"
    model.save(zip_path)

    sub = cards.submission(TINY, policy=str(zip_path), filter="uavnav_mj.eval.submit_example:lidar_cbf",
                           name="my-td3+lidar-cbf")
    card = cards.run_protocol(TINY, sub, allow_dirty=True)
    path = cards.write_card(tmp_path / "my-td3.json", card, allow_dirty=True)
    again = cards.read_card(path, allow_dirty=True)
    assert again["submission"]["kind"] == "policy+filter" and again["submission"]["policy_sha256"]
    page = leaderboard.build([again], tmp_path / "board")
    assert "my-td3+lidar-cbf" in page.read_text()
