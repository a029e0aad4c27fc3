"""The GE search loop of thesis Algorithm 1 as an ask/tell object.

The object only breeds and bookkeeps: the caller maps genotypes, runs the episodes and
reports fitness (higher is better; an unmappable genotype gets −1000). Keeping evaluation
outside makes the search independent of grammars, environments and executors, and lets the
caller evaluate in parallel however it likes.

The object holds **no random generator**. The caller spawns one ``numpy.random.Generator``
per generation from ``numpy.random.SeedSequence(seed)`` and passes it to :meth:`ask`
(generation 0 builds the initial population). Together with :meth:`state` this is what makes
an interrupted and resumed run identical to an uninterrupted one: the checkpoint needs no
generator state, only the generation number to know which child generator comes next.

Typical loop (fresh or resumed; generator ``g`` breeds generation ``g``, 0 = initial)::

    seeds = np.random.SeedSequence(seed).spawn(n_g + 1)
    ge = GrammaticalEvolution.from_state(params, saved) if saved else GrammaticalEvolution(params)
    while ge.next_rng_index <= n_g:
        # asked(): the untold genotypes of a checkpoint taken between ask and tell, else ask
        genotypes = ge.asked(np.random.default_rng(seeds[ge.next_rng_index]))
        ge.tell([evaluate(x) for x in genotypes])
        save(ge.state())
    genotype, fitness = ge.best()
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, TypeVar

import numpy as np
from numpy.typing import NDArray

from dtcc.errors import ConfigError
from dtcc.ge.genotype import Genotype, Population, as_population, random_population
from dtcc.ge.operators import CROSSOVER, MUTATION, REPLACEMENT, SELECTION, elite_mask, resolve
from dtcc.validate import check_codons, check_int, check_probability

__all__ = ["STATE_FORMAT", "GEParams", "GrammaticalEvolution"]

STATE_FORMAT = "dtcc.ge/1"
"""The ``format`` tag of :meth:`GrammaticalEvolution.state` dictionaries."""

Fitness = NDArray[np.float64]
_Array = TypeVar("_Array", bound=NDArray[Any])


@dataclass(frozen=True, slots=True)
class GEParams:
    """Hyperparameters of the GE search (thesis Tables 3.4–3.6); defaults: CartPole oblique.

    Validated once at construction, operator names included, so a bad config fails before
    any episode runs. Errors name the config key as ``ge.<field>``.
    """

    n_p: int = 200
    """Population size ``n_p``; also the number of tournaments and offspring per generation."""
    genotype_length: int = 100
    """Codons per genotype ``s_i``; it bounds the size of the tree (fixed-length GE)."""
    codon_max: int = 40_000
    """Codons lie in ``[0, codon_max)``; much greater than any production count (see below)."""
    p_x: float = 0.0
    """Probability that a pair of selected parents is crossed (thesis: 0 or 0.1)."""
    p_m: float = 1.0
    """Probability that an offspring is mutated at all (thesis: 1)."""
    p_c: float = 0.1
    """Per-codon mutation probability within a mutated offspring (thesis: 0.1 or 0.05)."""
    tournament: int = 2
    """Tournament size ``s_t``: entrants drawn per selected parent (thesis: 2)."""
    elitism: int = 0
    """The ``k`` fittest slots are never replaced in a generation (thesis: 0, not used)."""
    selection: str = "tournament"
    """Selection operator name, a key of ``dtcc.ge.SELECTION``."""
    crossover: str = "one_point"
    """Crossover operator name, a key of ``dtcc.ge.CROSSOVER``."""
    mutation: str = "uniform"
    """Mutation operator name, a key of ``dtcc.ge.MUTATION``."""
    replacement: str = "parents"
    """Replacement name (``dtcc.ge.REPLACEMENT``): ``parents`` is the thesis' (own parent)."""

    # Why codon_max = 40 000: the thesis code draws codons in [0, 40 000] (we use the
    # half-open [0, 40 000)), and the largest production list of the thesis grammars is
    # 2 000 (RANGE(-1, 1, 0.001)). codon % n over [0, m) favours some residues by at most one
    # part in floor(m / n): exact for n = 2 000, at most 5 % for any list up to 2 000;
    # grammars with longer lists need a larger value.

    def __post_init__(self) -> None:
        """Reject out-of-range values and unknown operator names with a ``ConfigError``."""
        check_int("ge.n_p", self.n_p, low=2)
        check_int("ge.genotype_length", self.genotype_length, low=1)
        check_codons("ge", self.n_p, self.genotype_length)
        check_int("ge.codon_max", self.codon_max, low=2, high=2**62)
        for name in ("p_x", "p_m", "p_c"):
            check_probability(f"ge.{name}", getattr(self, name))
        check_int("ge.tournament", self.tournament, low=1, high=self.n_p)
        check_int("ge.elitism", self.elitism, low=0, high=self.n_p - 1)
        for kind, registry in (
            ("selection", SELECTION),
            ("crossover", CROSSOVER),
            ("mutation", MUTATION),
            ("replacement", REPLACEMENT),
        ):
            name = getattr(self, kind)
            if not isinstance(name, str) or name not in registry:
                known = ", ".join(sorted(registry))
                raise ConfigError(f"ge.{kind}", f"unknown {kind} {name!r} (known: {known})")


class GrammaticalEvolution:
    """Ask/tell GE with the thesis' parent replacement; holds no random generator.

    Calls alternate ``ask, tell, ask, tell, …``. The first :meth:`ask` returns the random
    initial population and the first :meth:`tell` records its fitness (generation 0); every
    later pair breeds one generation by selection, crossover and mutation, then merges the
    evaluated offspring with the replacement operator and increments :attr:`generation`.
    Returned and exposed arrays are read-only, so a caller cannot corrupt the search state.
    """

    def __init__(self, params: GEParams) -> None:
        """Start an empty search (no population until the first ask/tell).

        Args:
            params: Validated hyperparameters; operators are resolved from their names here.
        """
        self.params = params
        self._select = resolve("selection", params.selection)
        self._cross = resolve("crossover", params.crossover)
        self._mutate = resolve("mutation", params.mutation)
        self._replace = resolve("replacement", params.replacement)
        self._generation = 0
        self._population: Population | None = None
        self._fitness: Fitness | None = None
        self._best: tuple[Genotype, float] | None = None
        self._pending: Population | None = None
        self._parents: NDArray[np.int64] | None = None  # None while pending is generation 0

    @property
    def generation(self) -> int:
        """Offspring generations merged so far (0 once the initial population is told)."""
        return self._generation

    @property
    def awaiting_fitness(self) -> bool:
        """True between an :meth:`ask` and its :meth:`tell`."""
        return self._pending is not None

    @property
    def next_rng_index(self) -> int:
        """Which per-generation generator the next (or the pending) ask uses.

        0 for the initial population, ``g`` for offspring generation ``g`` — i.e. the index
        of the ``SeedSequence`` child to pass; a resumed run reads it instead of counting.
        """
        return 0 if self._population is None else self._generation + 1

    def pending(self) -> list[Genotype]:
        """The genotypes of an ask not yet told (empty if none), e.g. after a resume."""
        return [] if self._pending is None else list(self._pending)

    @property
    def population(self) -> Population:
        """The current ``(n_p, genotype_length)`` genotypes (read-only).

        Raises:
            RuntimeError: The initial population has not been told its fitness yet.
        """
        if self._population is None:
            raise RuntimeError("GE has no evaluated population yet: ask() then tell() first")
        return self._population

    @property
    def fitness(self) -> Fitness:
        """Fitness of each row of :attr:`population` (read-only).

        Raises:
            RuntimeError: The initial population has not been told its fitness yet.
        """
        if self._fitness is None:
            raise RuntimeError("GE has no evaluated population yet: ask() then tell() first")
        return self._fitness

    def best(self) -> tuple[Genotype, float]:
        """The best genotype ever told and its fitness; among equals, the first one told.

        It is remembered even when replacement did not keep it (or, with generational
        replacement, lost it), so the run's answer never gets worse.

        Raises:
            RuntimeError: Nothing has been told yet.
        """
        if self._best is None:
            raise RuntimeError("GE has no best individual yet: ask() then tell() first")
        return self._best

    def ask(self, rng: np.random.Generator) -> list[Genotype]:
        """Return the genotypes to evaluate next, in the order :meth:`tell` expects fitness.

        Args:
            rng: This generation's generator (the caller spawns one per generation).

        Returns:
            ``n_p`` read-only genotypes: the initial population on the first call, offspring
            afterwards.

        Raises:
            RuntimeError: The previous ask has not been told its fitness.
        """
        if self._pending is not None:
            raise RuntimeError("GE ask() called twice: tell() the fitness of the last ask first")
        p = self.params
        if self._population is None or self._fitness is None:
            pending = random_population(p.n_p, p.genotype_length, p.codon_max, rng)
        else:
            self._parents = _frozen(self._select(self._fitness, p.n_p, p.tournament, rng))
            crossed = self._cross(self._population[self._parents], p.p_x, rng)
            pending = self._mutate(crossed, p.p_m, p.p_c, p.codon_max, rng)
        self._pending = _frozen(pending)
        return list(self._pending)

    def asked(self, rng: np.random.Generator) -> list[Genotype]:
        """The genotypes awaiting fitness: a resumed checkpoint's untold ones, else an ask.

        A run resumed from a checkpoint written between ``ask`` and ``tell`` must evaluate
        exactly what was asked then; every caller gets that from here.
        """
        return self.pending() if self.awaiting_fitness else self.ask(rng)

    def adopt(self, slot: int, genotype: Sequence[int]) -> None:
        """Put ``genotype`` in offspring ``slot`` of the pending ask (chapter 6 adoption).

        The team kind copies one population's best into the others' offspring before they
        are told; the slot keeps its parents, as the thesis' adoption replaces an offspring.

        Raises:
            RuntimeError: Nothing is pending.
            ValueError: The genotype's length or codons do not fit these parameters.
        """
        if self._pending is None:
            raise RuntimeError("GE adopt() needs a pending ask")
        row = np.array(genotype, dtype=np.int64)
        p = self.params
        if row.shape != (p.genotype_length,) or row.min() < 0 or row.max() >= p.codon_max:
            raise ValueError(f"cannot adopt a genotype of shape {row.shape} into this search")
        pending = self._pending.copy()
        pending[slot] = row
        self._pending = _frozen(pending)

    def tell(self, fitnesses: Sequence[float] | Fitness) -> None:
        """Record the fitness of the genotypes of the last :meth:`ask`, in the same order.

        The first call sets the initial population; later calls merge the offspring with
        the configured replacement (elite slots, if any, are protected) and advance
        :attr:`generation`.

        Args:
            fitnesses: One finite number per asked genotype; higher is better.

        Raises:
            RuntimeError: There was no ask to answer.
            ValueError: Wrong count, or a value that is not a finite number.
        """
        if self._pending is None:
            raise RuntimeError("GE tell() without ask(): nothing is waiting for fitness")
        told = _check_fitness(fitnesses, len(self._pending))
        if self._population is None or self._fitness is None or self._parents is None:
            self._population, self._fitness = self._pending, _frozen(told)
        else:
            protected = elite_mask(self._fitness, self.params.elitism)
            population, fitness = self._replace(
                self._population, self._fitness, self._parents, self._pending, told, protected
            )
            self._population, self._fitness = _frozen(population), _frozen(fitness)
            self._generation += 1
        self._remember_best(self._pending, told)
        self._pending, self._parents = None, None

    def _remember_best(self, genotypes: Population, fitness: Fitness) -> None:
        i = int(np.argmax(fitness))  # first maximum: first told among equals
        if self._best is None or fitness[i] > self._best[1]:
            self._best = (_frozen(genotypes[i].copy()), float(fitness[i]))

    def state(self) -> dict[str, Any]:
        """A checkpoint of plain JSON types; :meth:`from_state` restores it exactly.

        Shape (``None`` where nothing exists yet)::

            {"format": "dtcc.ge/1", "generation": int,
             "population": [[int, ...], ...] | None, "fitness": [float, ...] | None,
             "best": {"genotype": [int, ...], "fitness": float} | None,
             "pending": None | {"genotypes": [[int, ...], ...],
                                "parents": [int, ...] | None}}

        ``pending`` holds asked-but-untold genotypes; its ``parents`` (their parents' slots)
        is ``None`` for the initial population. Floats survive ``json.dumps``/``loads``
        exactly, so a resumed run is bit-identical.
        """
        best = self._best
        return {
            "format": STATE_FORMAT,
            "generation": self._generation,
            "population": None if self._population is None else self._population.tolist(),
            "fitness": None if self._fitness is None else self._fitness.tolist(),
            "best": None if best is None else {"genotype": best[0].tolist(), "fitness": best[1]},
            "pending": None
            if self._pending is None
            else {
                "genotypes": self._pending.tolist(),
                "parents": None if self._parents is None else self._parents.tolist(),
            },
        }

    @classmethod
    def from_state(cls, params: GEParams, state: Mapping[str, Any]) -> GrammaticalEvolution:
        """Rebuild a search from :meth:`state` output (e.g. a checkpoint read back as JSON).

        Args:
            params: The run's hyperparameters; the state's shapes must agree with them.
            state: A dictionary of the :meth:`state` shape.

        Returns:
            A search that continues exactly where the saved one stopped.

        Raises:
            ConfigError: Wrong format tag, missing key, bad type or shape, codon out of range,
                or an inconsistent combination (e.g. offspring pending without a population).
        """
        ge = cls(params)
        reader = _StateReader(params, state)
        ge._generation = reader.generation()
        ge._population, ge._fitness, ge._best = reader.population()
        ge._pending, ge._parents = reader.pending(has_population=ge._population is not None)
        if ge._population is None and ge._generation:
            raise ConfigError(_WHERE, "generation > 0 but no population")
        return ge


_WHERE = "checkpoint: ge"


class _StateReader:
    """Validates one state dictionary piece by piece, with errors naming the bad key."""

    def __init__(self, params: GEParams, state: Mapping[str, Any]) -> None:
        if not isinstance(state, Mapping):
            raise ConfigError(_WHERE, f"state must be a JSON object, got {type(state).__name__}")
        missing = {"format", "generation", "population", "fitness", "best", "pending"} - set(
            state
        )
        if missing:
            raise ConfigError(_WHERE, f"missing key(s): {', '.join(sorted(missing))}")
        if state["format"] != STATE_FORMAT:
            raise ConfigError(f"{_WHERE}.format", f"expected {STATE_FORMAT!r}")
        self.params, self.state = params, state

    def generation(self) -> int:
        value = self.state["generation"]
        if not isinstance(value, int) or isinstance(value, bool) or value < 0:
            raise ConfigError(f"{_WHERE}.generation", f"must be an integer >= 0, got {value!r}")
        return value

    def rows(self, value: Any, key: str) -> Population:
        if not isinstance(value, list) or not all(isinstance(r, list) for r in value):
            raise ConfigError(f"{_WHERE}.{key}", "must be a list of lists of integers")
        if len(value) != self.params.n_p:
            raise ConfigError(f"{_WHERE}.{key}", f"has {len(value)} rows, n_p is {self.params.n_p}")
        p = self.params
        return _frozen(as_population(value, p.genotype_length, p.codon_max, f"{_WHERE}.{key}"))

    def population(self) -> tuple[Population | None, Fitness | None, tuple[Genotype, float] | None]:
        raw, fit, best = (self.state[k] for k in ("population", "fitness", "best"))
        if raw is None:
            if fit is not None or best is not None:
                raise ConfigError(_WHERE, "fitness or best given without a population")
            return None, None, None
        population = self.rows(raw, "population")
        fitness = _frozen(_check_fitness(fit, self.params.n_p, f"{_WHERE}.fitness"))
        if not isinstance(best, Mapping) or set(best) != {"genotype", "fitness"}:
            raise ConfigError(f"{_WHERE}.best", "must be {genotype, fitness}")
        p = self.params
        genotype = as_population(
            [best["genotype"]], p.genotype_length, p.codon_max, f"{_WHERE}.best"
        )[0]
        value = _check_fitness([best["fitness"]], 1, f"{_WHERE}.best.fitness")[0]
        return population, fitness, (_frozen(genotype), float(value))

    def pending(self, has_population: bool) -> tuple[Population | None, NDArray[np.int64] | None]:
        raw = self.state["pending"]
        if raw is None:
            return None, None
        if not isinstance(raw, Mapping) or set(raw) != {"genotypes", "parents"}:
            raise ConfigError(f"{_WHERE}.pending", "must be {genotypes, parents}")
        genotypes = self.rows(raw["genotypes"], "pending.genotypes")
        parents = raw["parents"]
        if parents is None:
            if has_population:
                raise ConfigError(f"{_WHERE}.pending.parents", "missing for offspring")
            return genotypes, None
        if not has_population:
            raise ConfigError(f"{_WHERE}.pending", "offspring pending without a population")
        n = self.params.n_p
        if (
            not isinstance(parents, list)
            or len(parents) != n
            or not all(isinstance(s, int) and not isinstance(s, bool) for s in parents)
            or not all(0 <= s < n for s in parents)
        ):
            raise ConfigError(f"{_WHERE}.pending.parents", f"must be {n} slot indices in [0, {n})")
        return genotypes, _frozen(np.array(parents, dtype=np.int64))


def _check_fitness(values: Any, n: int, where: str | None = None) -> Fitness:
    """Convert told fitness to a float array; ``ValueError`` (or ``ConfigError`` at ``where``)."""
    try:
        array = np.array(values, dtype=np.float64)
        ok = array.shape == (n,) and bool(np.isfinite(array).all())
    except (TypeError, ValueError):
        ok = False
    if not ok:
        what = f"expected {n} finite numbers (give an invalid genotype -1000, not NaN)"
        if where is not None:
            raise ConfigError(where, what)
        raise ValueError(f"GE tell(): {what}, got {values!r:.200}")
    return array


def _frozen(array: _Array) -> _Array:
    """Mark an array read-only, so views handed out cannot alter the search state."""
    array.flags.writeable = False
    return array
