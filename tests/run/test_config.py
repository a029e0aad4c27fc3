import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from dtcc.config import RunConfig, dump_toml, from_dict, load
from dtcc.errors import ConfigError

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
# Tabular, team and vision experiments have their own loaders (tests/tabular, tests/marl,
# tests/vision).
RL_EXAMPLES = sorted(p for p in EXAMPLES.rglob("*.toml") if tomllib.loads(p.read_text())
                     .get("task", {}).get("kind") not in ("tabular", "team", "vision"))


@pytest.mark.parametrize("path", RL_EXAMPLES, ids=lambda p: p.name)
def test_every_example_loads(path: Path) -> None:
    config = load(path)
    assert config.ge.n_p >= 2 and config.run.generations >= 1


def test_thesis_table_3_4_orthogonal_values() -> None:
    config = load(EXAMPLES / "cartpole_orthogonal.toml")
    assert (config.ge.n_p, config.run.generations, config.ge.genotype_length) == (200, 100, 1024)
    assert (config.ge.p_x, config.ge.p_m, config.ge.p_c, config.ge.tournament) == (0, 1, 0.1, 2)
    assert config.qlearning.epsilon == 0.05 and config.qlearning.learning_rate == 0.001
    assert config.qlearning.discount == 0.9 and config.fitness.episodes == 10


def test_lunarlander_uses_auto_learning_rate_and_early_stopping() -> None:
    config = load(EXAMPLES / "lunarlander_oblique.toml")
    assert config.qlearning.learning_rate == "auto"
    assert config.fitness.early_stopping == 30 and config.fitness.episodes == 1000


def test_dump_then_load_round_trips(tmp_path: Path) -> None:
    config = load(EXAMPLES / "quick" / "cartpole.toml")
    file = tmp_path / "c.toml"
    file.write_text(dump_toml(config))
    again = load(file)
    assert dump_toml(again) == dump_toml(config)


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"ge": {"n_pop": 3}}, "config: ge.n_pop: unknown key"),
        ({"ge": {"n_p": "many"}}, "config: ge.n_p: expected an integer, got 'many'"),
        ({"ge": {"n_p": 2.5}}, "config: ge.n_p: expected an integer, got 2.5"),
        ({"qlearning": {"learning_rate": "fast"}}, "qlearning.learning_rate"),
        ({"task": {"features": "zscore"}}, "config: task.features: must be one of"),
        ({"gee": {}}, "config: gee: unknown section"),
        ({"run": {"workers": 0}}, "run.workers: must be >= 1, got 0"),
        ({"fitness": {"episodes": True}}, "fitness.episodes: expected an integer, got True"),
        ({"coevo": {"pairs": 3}}, "config: coevo.pairs: unknown key"),
        ({"coevo": {"population": 4, "selection": 5}}, "coevo.selection: must be <="),
        ({"coevo": {"n_pairs": 10**12}}, "coevo.n_pairs: must be in [1, 100000]"),
        ({"coevo": {"population": 10**9, "selection": 5}}, "coevo.population: must be in"),
    ],
)
def test_bad_config_is_one_clear_error(data: dict, message: str) -> None:
    with pytest.raises(ConfigError) as info:
        from_dict(data)
    assert message in str(info.value)
    assert "\n" not in str(info.value)


def test_defaults_are_complete() -> None:
    text = dump_toml(RunConfig())
    for section in ("[task]", "[grammar]", "[ge]", "[qlearning]", "[fitness]", "[test]", "[run]"):
        assert section in text


def test_continuous_examples_carry_table_4_2() -> None:
    for name in ("mountaincar_continuous.toml", "lunarlander_continuous.toml"):
        config = load(EXAMPLES / name)
        assert config.coevo is not None
        assert (config.coevo.population, config.coevo.selection, config.coevo.n_actions,
                config.coevo.n_pairs) == (100, 10, 8, 200)
        assert (config.coevo.init_mean, config.coevo.init_std) == (0.0, 1.0)
        assert (config.ge.n_p, config.run.generations, config.ge.genotype_length,
                config.ge.tournament, config.ge.p_x) == (200, 40, 100, 3, 0.0)
        assert (config.qlearning.epsilon, config.qlearning.epsilon_decay) == (1.0, 0.99)
        assert config.qlearning.learning_rate == "auto"
        assert (config.fitness.episodes, config.fitness.early_stopping) == (1000, 30)
    assert load(EXAMPLES / "mountaincar_continuous.toml").ge.p_c == 0.05
    assert load(EXAMPLES / "lunarlander_continuous.toml").qlearning.q_high == 0.0


def test_the_coevo_section_is_optional_and_absent_from_discrete_dumps(tmp_path: Path) -> None:
    discrete = load(EXAMPLES / "quick" / "cartpole.toml")
    assert discrete.coevo is None and "[coevo]" not in dump_toml(discrete)
    continuous = load(EXAMPLES / "quick" / "mountaincar_continuous.toml")
    file = tmp_path / "c.toml"
    file.write_text(dump_toml(continuous))
    assert load(file).coevo == continuous.coevo and "[coevo]" in file.read_text()


THESIS_SWITCHES = {
    ("ge", "replacement"): "parents",
    ("qlearning", "always_bootstrap"): True,
    ("qlearning", "ties"): "random",
    ("qlearning", "visit_offset"): 1,
    ("fitness", "early_stopping_score"): "all",
}


@pytest.mark.parametrize("path", RL_EXAMPLES, ids=lambda p: p.name)
def test_every_thesis_config_states_the_thesis_method(path: Path) -> None:
    # Explicitly in the file (not left to defaults), so a reader sees the method it runs.
    raw = tomllib.loads(path.read_text())
    for (section, key), value in THESIS_SWITCHES.items():
        assert raw[section][key] == value, f"{path.name}: {section}.{key}"
    if "coevo" in raw:
        assert raw["coevo"]["clip"] is False
    config = load(path)
    assert (config.ge.replacement, config.qlearning.ties) == ("parents", "random")


def test_defaults_are_the_thesis_method() -> None:
    config = RunConfig()
    for (section, key), value in THESIS_SWITCHES.items():
        assert getattr(getattr(config, section), key) == value
    assert from_dict({"coevo": {}}).coevo is not None
    assert from_dict({"coevo": {}}).coevo.clip is False  # type: ignore[union-attr]


def _write(tmp_path: Path, text: str | bytes) -> Path:
    path = tmp_path / "c.toml"
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text)
    return path


ENV = '[task]\nenv = "CartPole-v1"\n'


def test_a_config_that_is_not_utf8_is_one_clear_error(tmp_path: Path) -> None:
    path = _write(tmp_path, ENV.encode() + b"# caf\xe9 au lait\n")
    with pytest.raises(ConfigError) as info:
        load(path)
    assert str(info.value) == (f"{path}: not UTF-8 text (byte 0xe9 at offset 32); "
                               "save it as UTF-8")


@pytest.mark.parametrize("text", ["", "[run]\nseed = 3\n", "[task]\nfeatures = \"minmax\"\n"])
def test_a_config_must_name_its_environment(tmp_path: Path, text: str) -> None:
    path = _write(tmp_path, text)
    with pytest.raises(ConfigError) as info:
        load(path)
    assert info.value.where == f"{path}: task.env" and "missing" in info.value.what
    assert load(_write(tmp_path, ENV + text.replace("[task]\n", ""))).task.env == "CartPole-v1"


@pytest.mark.parametrize(
    ("body", "key", "what"),
    [
        ("[grammar]\nmax_wraps = -1\n", "grammar.max_wraps", "must be >= 0, got -1"),
        ("[run]\nseed = -1\n", "run.seed", "must be >= 0, got -1"),
        ("[ge]\nn_p = 1\n", "ge.n_p", "must be >= 2, got 1"),
        ("[qlearning]\ndiscount = 1.5\n", "qlearning.discount", "probability in [0, 1]"),
        ("[qlearning]\nvisit_offset = -1\n", "qlearning.visit_offset", "must be >= 0"),
        ("[qlearning]\nties = \"last\"\n", "qlearning.ties", "must be one of 'random', 'first'"),
        ("[fitness]\nepisodes = 0\n", "fitness.episodes", "must be >= 1, got 0"),
        ("[test]\nnoise = -0.5\n", "test.noise", "must be >= 0.0, got -0.5"),
        ("[coevo]\nselection = 0\n", "coevo.selection", "must be in [1, 100000], got 0"),
    ],
)
def test_range_errors_name_the_file_like_type_errors(tmp_path: Path, body: str, key: str,
                                                     what: str) -> None:
    path = _write(tmp_path, ENV + body)
    with pytest.raises(ConfigError) as info:
        load(path)
    assert info.value.where == f"{path}: {key}"
    assert what in info.value.what and "\n" not in str(info.value)


@pytest.mark.parametrize(
    ("value", "what"),
    [("true", "expected a number or 'auto', got True"),
     ('"fast"', "expected a number or 'auto', got 'fast'"),
     ("[0.1]", "expected a number or 'auto', got [0.1]")],
)
def test_learning_rate_type_error_reads_as_a_number_or_auto(tmp_path: Path, value: str,
                                                            what: str) -> None:
    path = _write(tmp_path, ENV + f"[qlearning]\nlearning_rate = {value}\n")
    with pytest.raises(ConfigError) as info:
        load(path)
    assert info.value.where == f"{path}: qlearning.learning_rate"
    assert info.value.what == what and "Union" not in str(info.value)


@pytest.mark.parametrize(
    ("body", "args", "fragment"),
    [
        (ENV.encode() + b"# \xff\n", (), "not UTF-8 text (byte 0xff"),
        (b"", (), "task.env: missing"),
        (ENV.encode() + b"[run]\nseed = -1\n", (), "c.toml: run.seed: must be >= 0, got -1"),
        (ENV.encode(), ("--seed", "-1"), "run.seed: must be >= 0, got -1"),
        (ENV.encode() + b"[grammar]\nmax_wraps = -1\n", (), "grammar.max_wraps: must be >= 0"),
    ],
)
def test_the_cli_refuses_bad_configs_with_one_line(tmp_path: Path, body: bytes,
                                                   args: tuple[str, ...], fragment: str) -> None:
    path = _write(tmp_path, body)
    done = subprocess.run([sys.executable, "-m", "dtcc.cli", "evolve", str(path), "--quiet",
                           "--out", str(tmp_path / "run"), *args],
                          capture_output=True, text=True, timeout=120)
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 2 and len(lines) == 1, done.stderr
    assert lines[0].startswith("dtcc: error: ") and fragment in lines[0], lines[0]
    assert not (tmp_path / "run").exists()


def test_task_kind_picks_the_loader_and_never_raises(tmp_path: Path) -> None:
    from dtcc.config import task_kind

    cases = {"team.toml": '[task]\nkind = "team"\n',
             "plain.toml": '[task]\nenv = "CartPole-v1"\n', "odd.toml": "[task]\nkind = 3\n",
             "broken.toml": "[task\n", "flat.toml": 'task = "x"\n'}
    for name, text in cases.items():
        (tmp_path / name).write_text(text)
    assert task_kind(tmp_path / "team.toml") == "team"
    assert [task_kind(tmp_path / n) for n in ("plain.toml", "odd.toml", "broken.toml",
                                               "flat.toml", "missing.toml")] == [None] * 5
