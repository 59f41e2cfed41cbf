"""The corpus sweep on a sample that fits the test suite's time: the opening measures of a
few violin parts of music21's corpus, one per composer not animated elsewhere in the tests,
through load_score, finger() and animate(). `make sweep` runs every violin part whole."""

from __future__ import annotations

import pytest
from music21 import corpus

import violinhand
from corpus_sweep import candidate_works, is_violin_part, sweep_work
from test_chords import assert_fingering_holds_its_chords, assert_plays_its_chords, chords_of

SAMPLE = [
    "bach/bwv248.42-4.mxl",
    "beethoven/opus59no2/movement3.mxl",
    "corelli/opus3no1/1grave.xml",
    "haydn/opus74no1/movement3.mxl",
    "schumann_robert/opus41no1/movement2.mxl",
]
MEASURES = 8


def test_the_candidates_are_the_corpus_works_that_name_a_violin() -> None:
    works = candidate_works()
    assert set(SAMPLE) <= set(works)
    assert "mozart/k155/movement1.mxl" in works and "haydn/opus1no1/movement4.mxl" in works
    assert not any(work.startswith(("palestrina/", "monteverdi/")) for work in works)  # voices


def test_the_violins_of_a_quartet_are_swept_not_its_viola_and_cello() -> None:
    # This file gives every part a violin instrument; the names tell them apart.
    parts = corpus.parse("beethoven/opus18no1/movement4.mxl").parts
    assert [is_violin_part(part) for part in parts] == [True, True, False, False]


@pytest.mark.parametrize("work", SAMPLE)
def test_every_violin_part_of_the_sample_plays(work: str) -> None:
    outcomes = list(sweep_work(work, fps=10.0, measures=MEASURES))
    assert outcomes, "no violin part found"
    for outcome in outcomes:
        assert outcome.kind == "ok", outcome
        assert outcome.notes > 0 and outcome.frames > 0


def test_clara_schumanns_trio_chord_in_measure_57_plays() -> None:
    # Found by the sweep: the chord C4 A4 D#5 was fingered with the third finger on both the
    # G and the A string, which the motion's timeline refuses.
    measure = corpus.parse("schumann_clara/opus17/movement3.xml").measures(57, 57)
    score = violinhand.load_score(measure, part=0)
    assert any(len(members) == 3 for members in chords_of(score))
    assert_fingering_holds_its_chords(violinhand.finger(score))
    assert_plays_its_chords(score, violinhand.animate(score, fps=10, progress=False))
