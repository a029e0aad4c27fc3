import tomllib
from pathlib import Path

import pytest

from dtcc.config import RunConfig, dump_toml, from_dict, load
from dtcc.errors import ConfigError

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
# Tabular experiments have their own loader (dtcc.tabular.config, tested in tests/tabular).
RL_EXAMPLES = sorted(p for p in EXAMPLES.rglob("*.toml")
                     if tomllib.loads(p.read_text()).get("task", {}).get("kind") != "tabular")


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
