"""Workers map their own genotypes and get a generation in guided chunks; nothing else changes.

A :class:`GenotypeJob` must give exactly the evaluation the parent-mapped :class:`Job` gave
(same tree or arrays, same seed), on both backends, in this process and in a pool; and the
chunks must cover every job once, in order, larger ones first.
"""

from __future__ import annotations

import pickle
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from dtcc.config import RunConfig, load
from dtcc.ge import GrammaticalEvolution
from dtcc.kinds.episodic import FitnessWorker, GenotypeJob, Job, evaluation_seed, mapper_for
from dtcc.run import SerialExecutor, make_executor, map_jobs
from dtcc.run.executor import guided_chunks
from dtcc.run.seeds import generator
from tests.runs import tiny_cartpole


@pytest.mark.parametrize(("n", "workers"), [(0, 2), (1, 2), (7, 2), (200, 2), (200, 4),
                                             (1000, 3)])
def test_guided_chunks_cover_every_job_once_larger_first(n: int, workers: int) -> None:
    chunks = guided_chunks(n, workers)
    assert [i for start, stop in chunks for i in range(start, stop)] == list(range(n))
    sizes = [stop - start for start, stop in chunks]
    assert sizes == sorted(sizes, reverse=True)
    if n >= 2 * workers:
        assert sizes[0] == -(-n // (2 * workers)) and sizes[-1] == 1


@pytest.mark.parametrize(("codon_max", "dtype"), [(256, np.uint8), (40_000, np.uint16),
                                                  (2**32, np.uint32), (2**40, np.int64)])
def test_a_genotype_job_narrows_its_codons_and_gives_them_back(codon_max: int,
                                                              dtype: type) -> None:
    genotype = np.random.default_rng(1).integers(0, codon_max, 64, dtype=np.int64)
    genotype[0] = codon_max - 1
    job = GenotypeJob.of(genotype, codon_max, 3, 5)
    back = pickle.loads(pickle.dumps(job))
    assert np.dtype(back.dtype) == np.dtype(dtype) and (back.generation, back.index) == (3, 5)
    assert back.genotype().dtype == np.int64 and np.array_equal(back.genotype(), genotype)


def _config(tmp_path: Path, backend: str) -> RunConfig:
    config = load(tiny_cartpole(tmp_path / f"{backend}.toml", tmp_path / backend, n_p=12,
                                genotype_length=200))
    return replace(config, fitness=replace(config.fitness, backend=backend))


def _genotypes(config: RunConfig) -> list[np.ndarray]:
    return GrammaticalEvolution(config.ge).asked(generator(config.run.seed, "search", 0))


@pytest.mark.parametrize("backend", ["gymnasium", "native"])
def test_a_worker_mapping_a_genotype_evaluates_what_the_parent_mapped(
        tmp_path: Path, backend: str) -> None:
    config = _config(tmp_path, backend)
    mapper = mapper_for(config)
    genotypes = _genotypes(config)
    codon_max = config.ge.codon_max
    parent = [Job.of(mapper(g), evaluation_seed(config, 0, i)) for i, g in enumerate(genotypes)]
    own = [GenotypeJob.of(g, codon_max, 0, i) for i, g in enumerate(genotypes)]
    with SerialExecutor(FitnessWorker, (config,)) as serial:
        expected = map_jobs(serial, parent)
    assert any(r.steps for r in expected)
    with SerialExecutor(FitnessWorker, (config, mapper)) as serial:
        assert map_jobs(serial, own) == expected
    with make_executor(2, FitnessWorker, (config, mapper)) as pool:
        assert map_jobs(pool, own) == expected


def test_each_worker_maps_with_buffers_of_its_own(tmp_path: Path) -> None:
    # A Dask worker's threads build their evaluators from the same arguments.
    mapper = mapper_for(_config(tmp_path, "native"))
    twin = mapper.own()
    assert mapper.flat is not None and twin.flat is not None
    assert twin.flat is not mapper.flat and twin.grammar is mapper.grammar
    for genotype in _genotypes(_config(tmp_path, "native")):
        mine, theirs = mapper(genotype), twin(genotype)
        assert (mine is None) == (theirs is None)
        if mine is not None and theirs is not None:
            assert mine.phenotype == theirs.phenotype
