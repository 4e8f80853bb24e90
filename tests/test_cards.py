"""The protocol, result cards and the leaderboard: a card validates against the shipped schema when
written and read, bad cards are one-line errors naming the file and the field, two runs of one
submission differ only where they must, and the leaderboard renders every card's row in a real
browser (headless Chromium)."""

import copy
import dataclasses
import json
import os
import shutil
import subprocess
import tempfile
from pathlib import Path
from types import MappingProxyType

import pytest

from uavnav_mj.eval import cards, leaderboard
from uavnav_mj.eval.protocol import PROTOCOLS, V1, protocol

# one seed a world, nominal and one stress condition: the protocol's machinery at a test's cost, as a
# protocol of its own (a card says which protocol it follows, and is checked against it)
TINY = dataclasses.replace(V1, version="uavnav-bench test", quick_episodes=1, conditions=MappingProxyType({
    "nominal": MappingProxyType({}), "latency-1": MappingProxyType({"sensing_latency": 1})}))


@pytest.fixture(scope="module")
def goal_card():
    PROTOCOLS["test"] = TINY
    try:
        sub = cards.submission(TINY, method_name="goal-cbf")
        yield cards.run_protocol(TINY, sub, allow_dirty=True)
    finally:
        PROTOCOLS.pop("test", None)


@pytest.fixture(autouse=True)
def _tiny_protocol_known():
    PROTOCOLS["test"] = TINY
    yield
    PROTOCOLS.pop("test", None)


def test_the_protocol_is_data_and_names_its_version():
    assert protocol("v1") is protocol("uavnav-bench v1") is V1 and set(PROTOCOLS) == {"v1", "test"}
    assert list(V1.seeds(False)) == list(range(1000, 1100)) and len(V1.seeds(True)) == 1000
    assert V1.conditions["nominal"] == {} and V1.conditions["cylinders-3mps"] == {"obstacle_speed_max": 3.0}
    json.dumps(V1.as_dict())  # all of it is data
    with pytest.raises(ValueError, match="protocol 'v0' is not known to this code"):
        protocol("v0")


def test_a_card_holds_every_metric_per_world_and_condition_and_validates(goal_card):
    cards.validate(goal_card)
    cells = {(r["world"], r["condition"]) for r in goal_card["results"]}
    assert cells == {(w, c) for w in ("DenseStatic", "DenseDynamic", cards.POOLED) for c in ("nominal", "latency-1")}
    nominal = next(r for r in goal_card["results"] if r["world"] == cards.POOLED and r["condition"] == "nominal")
    assert nominal["episodes"] == 2 and nominal["metrics"]["success"]["n"] == 2
    assert goal_card["submission"]["kind"] == "method" and len(goal_card["submission"]["digest"]) == 64
    assert goal_card["code"]["dirty"] in (True, False) and goal_card["protocol"] == "uavnav-bench test"


def test_two_runs_of_one_submission_differ_only_in_time_fields(goal_card):
    again = cards.run_protocol(TINY, cards.submission(TINY, method_name="goal-cbf"), allow_dirty=True)
    assert cards.stable_part(again) == cards.stable_part(goal_card)


def test_a_killed_protocol_run_resumes_from_its_stream(goal_card, tmp_path):
    sub = cards.submission(TINY, method_name="goal-cbf")
    stream = cards.card_stream_path(tmp_path / "c.json")
    cards.run_protocol(TINY, sub, allow_dirty=True, stream=stream)
    lines = stream.read_text().splitlines()
    assert len(lines) == 1 + 4  # the plan, then the 2 worlds x 2 conditions
    stream.write_text("\n".join(lines[:3]) + "\n" + lines[3][:40])  # killed while writing the third row
    resumed = cards.run_protocol(TINY, sub, allow_dirty=True, stream=stream, resume=True)
    assert resumed.pop("resumed_episodes") == 2
    assert cards.stable_part(resumed) == cards.stable_part(goal_card)
    header = json.loads(stream.read_text().splitlines()[0])
    header["plan"]["run"] = "full"
    stream.write_text(json.dumps(header) + "\n")
    with pytest.raises(cards.CardError, match=r"c\.json\.episodes\.jsonl: field plan: .*run"):
        cards.run_protocol(TINY, sub, allow_dirty=True, stream=stream, resume=True)


def test_bad_cards_are_refused_in_one_line_naming_the_file_and_field(goal_card, tmp_path):
    path = tmp_path / "c.json"
    missing = {k: v for k, v in goal_card.items() if k != "machine"}
    path.write_text(json.dumps(missing))
    with pytest.raises(cards.CardError, match=f"{path}: field \\(top level\\): 'machine' is a required property"):
        cards.read_card(path, allow_dirty=True)
    wrong = copy.deepcopy(goal_card)
    wrong["results"][0]["metrics"]["success"]["k"] = "three"
    path.write_text(json.dumps(wrong))
    with pytest.raises(cards.CardError, match="field results/0/metrics/success/k: 'three' is not of type 'integer'"):
        cards.read_card(path, allow_dirty=True)
    unknown = {**goal_card, "protocol": "uavnav-bench v7"}
    path.write_text(json.dumps(unknown))
    with pytest.raises(cards.CardError, match="field protocol: protocol 'uavnav-bench v7' is not known"):
        cards.read_card(path, allow_dirty=True)
    small = copy.deepcopy(goal_card)
    small["protocol"] = "uavnav-bench v1"  # a v1 card must hold v1's 100 seeds and five conditions
    path.write_text(json.dumps(small))
    with pytest.raises(cards.CardError, match="field episodes_per_cell/seeds: 1 episodes"):
        cards.read_card(path, allow_dirty=True)
    dirty = copy.deepcopy(goal_card)
    dirty["code"]["dirty"] = True
    with pytest.raises(cards.CardError, match="field code/dirty: the card comes from a dirty tree"):
        cards.write_card(path, dirty)
    cards.write_card(path, dirty, allow_dirty=True)
    with pytest.raises(cards.CardError, match="field code/dirty: the card was written from a dirty tree"):
        cards.read_card(path)
    path.write_text("{not json")
    with pytest.raises(cards.CardError, match="not a readable JSON file"):
        cards.read_card(path)


def _variant(card, name, successes):
    out = copy.deepcopy(card)
    out["submission"] = {**out["submission"], "name": name, "digest": f"{abs(hash(name)):064x}"[-64:]}
    for r in out["results"]:
        m = r["metrics"]
        n = m["success"]["n"]
        k = min(n, successes)
        from uavnav_mj.core.stats import rate

        m["success"], m["collision"] = rate(k, n), rate(n - k, n)
    return out


def test_the_leaderboard_marks_who_cannot_be_told_from_the_leader(goal_card):
    strong = _variant(goal_card, "strong", 2)
    weak = _variant(goal_card, "weak", 0)
    data = {r["name"]: r for r in leaderboard.rows([strong, weak])}
    assert data["strong"]["leader"] and not data["weak"]["leader"]
    assert not data["weak"]["distinguishable"]  # 0/2 and 2/2: the Wilson intervals of two episodes overlap
    other = {**strong, "protocol": "uavnav-bench v1"}
    with pytest.raises(cards.CardError, match="different protocol versions"):
        leaderboard.build([strong, other], Path(tempfile.mkdtemp()))


def _chromium() -> str | None:
    return shutil.which("chromium") or shutil.which("chromium-browser") or shutil.which("google-chrome")


def test_the_leaderboard_page_renders_every_card_in_a_real_browser(goal_card, tmp_path):
    browser = _chromium()
    if browser is None:
        if os.environ.get("UAVNAV_REQUIRE_CHROMIUM"):
            pytest.fail("UAVNAV_REQUIRE_CHROMIUM is set and no Chromium is installed (scripts/setup.sh installs it)")
        pytest.skip("no Chromium here (scripts/setup.sh installs Debian's chromium)")
    page = leaderboard.build([_variant(goal_card, f"method-{i}", i % 3) for i in range(3)], tmp_path / "board")
    profile = tmp_path / "profile"
    out = subprocess.run([browser, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                          "--disable-background-networking", "--disable-component-update", "--disable-sync",
                          f"--user-data-dir={profile}", "--dump-dom", page.as_uri()],
                         capture_output=True, text=True, timeout=120)
    dom = out.stdout
    assert out.returncode == 0, out.stderr[-2000:]
    assert dom.count('<tr class="row') == 3, dom[:2000]  # the table is built by the page's script
    assert all(f"method-{i}" in dom for i in range(3)) and "leader" in dom and "<svg" in dom


def test_two_cards_compare_paired_on_their_seeds(goal_card, tmp_path, capsys):
    from uavnav_mj.eval import compare

    a, b = tmp_path / "a.json", tmp_path / "b.json"
    cards.write_card(a, goal_card, allow_dirty=True)
    other = copy.deepcopy(goal_card)
    other["submission"]["name"] = "goal-again"
    cards.write_card(b, other, allow_dirty=True)
    rows = cards.episode_rows(cards.read_card(a, allow_dirty=True))
    assert [(r["world"], r["seed"]) for r in rows] == [("DenseStatic", 1000), ("DenseDynamic", 1000)]
    if goal_card["code"]["dirty"]:  # the command line refuses dirty cards, as it should
        with pytest.raises(SystemExit):
            compare.main([str(a), str(b)])
        assert "written from a dirty tree" in capsys.readouterr().err
    else:
        assert compare.main([str(a), str(b)]) == 0
        assert "not distinguishable" in capsys.readouterr().out
    old = copy.deepcopy(goal_card)
    for r in old["results"]:
        r.pop("outcomes", None)
        r.pop("mission_times", None)
    with pytest.raises(cards.CardError, match="holds no per-episode outcomes"):
        cards.episode_rows(old)
