"""The arrangement model, its prior and the posterior on hand-worked cases (thesis 6.2.2-6.2.4).

With the configured prior (table 6.2, zero cells at 0.01 %, uniform rows and gaps) the cells add
up to exactly 100 %, and the rows and gap factors each sum to 1 per (m, s) cell, so
P(n, m, s, dn, dm) = P(m, s) * 0.5 * (0.5 per relevant gap): easy to work out by hand.
"""
import pytest

from iropro.shelf import (Arrangement, ArrangementError, ArrangementPosterior, ArrangementPrior,
                          InferenceError, ObservedArrangement, Specification, load_config)
from iropro.shelf.arrangement import enumerate_arrangements

A = Arrangement.of
Obs = ObservedArrangement


@pytest.fixture(scope="module")
def cfg():
    return load_config()


@pytest.fixture(scope="module")
def post(cfg):
    return ArrangementPosterior(ArrangementPrior(cfg.prior, cfg.bounds))


# -- the model --------------------------------------------------------------------------------
def test_space_has_195_arrangements_and_irrelevant_gaps_are_dropped():
    space = list(enumerate_arrangements())
    # n=1: m=1 -> 5, m>1 -> 6*5*2 = 60; n=2: m=1 -> 5*2 = 10, m>1 -> 6*5*4 = 120
    assert len(space) == 195 == len(set(space))
    assert Arrangement(1, 3, 1, 1, 0) == Arrangement(1, 3, 1, None, 0)
    assert A([2, 1, 1, 0, 1]).column_gap is None


@pytest.mark.parametrize("values,message", [
    ([1, 9, 1, None, 0], "columns (m) must be 1..7"),
    ([3, 1, 1, 0, None], "rows (n) must be 1..2"),
    ([1, 1, 6], "stacks (s) must be 1..5"),
    ([2, 2, 1, 2, 0], "row_gap (d^n) must be 0..1"),
    ([2, 2, 1, None, 0], "row_gap is needed"),
    ([1, 1.5, 1], "whole number"),
])
def test_out_of_model_values_are_refused_with_the_range(values, message):
    with pytest.raises(ArrangementError) as e:
        A(values)
    assert message in str(e.value)


def test_describe_reads_the_special_values():
    assert A([2, 3, 5, 0, 1]).describe() == \
        "as many rows as fit x 3 columns x 5+ stacks, rows touching, columns apart"
    assert A([1, 1, 1]).describe() == "1 row x 1 column x 1 stack"


# -- the prior --------------------------------------------------------------------------------
def test_prior_by_hand(cfg):
    prior = ArrangementPrior(cfg.prior, cfg.bounds)
    assert prior.probabilities.sum() == pytest.approx(1.0)
    assert prior.of(A([1, 1, 1])) == pytest.approx(0.494 * 0.5)
    assert prior.of(A([2, 1, 1, 0])) == pytest.approx(0.494 * 0.5 * 0.5)
    assert prior.of(A([2, 2, 1, 1, 0])) == pytest.approx(0.296 * 0.5 * 0.25)
    assert prior.of(A([1, 7, 3, None, 0])) == pytest.approx(0.0001 * 0.5 * 0.5)   # zero cell
    ranked = [a.short() for a, _ in prior.ranked()[:5]]
    # the two n=2 gap variants tie: touching (smaller) first
    assert ranked == ["(1,1,1,-,-)", "(2,1,1,0,-)", "(2,1,1,1,-)", "(1,2,1,-,0)", "(1,2,1,-,1)"]


# -- elimination rules ------------------------------------------------------------------------
def test_nothing_placed_is_the_prior(post):
    b = post.update()
    assert [r.arrangement.short() for r in b.top()] == \
        ["(1,1,1,-,-)", "(2,1,1,0,-)", "(2,1,1,1,-)", "(1,2,1,-,0)"]
    assert b.top()[0].probability == pytest.approx(0.247)


def test_exceeded_rows_columns_stacks_have_zero_posterior(post):
    b = post.update(Obs(2, 3, 1, 0, 0))
    for a in (A([1, 3, 1, None, 0]), A([2, 2, 1, 0, 0]), A([2, 7, 5, 0, 1])):
        assert (b.rank_of(a) is None) == (a.columns < 3 or a.rows < 2 or a.column_gap == 1)
    # survivors: m >= 3, n = 2, both gaps touching; P(m,s) over m >= 3 is 8.0 % + 19 zero cells
    assert b.probability_of(A([2, 3, 1, 0, 0])) == pytest.approx(5.8 / 8.19)
    assert b.count == 5 * 5
    assert [r.arrangement.short() for r in b.top()] == \
        ["(2,3,1,0,0)", "(2,4,1,0,0)", "(2,3,2,0,0)", "(2,4,2,0,0)"]


def test_stacks_exceeded_but_more_stacks_stay_possible(post):
    b = post.update(Obs(1, 1, 3))
    assert b.rank_of(A([1, 1, 2])) is None
    # P(1,5) = 2.3 % beats P(1,3) = 0.7 %: a demonstration alone cannot prefer exactly 3 stacks
    # (1,1,5) 1.15, (2,1,5,0) and (2,1,5,1) 0.575 each, then (1,1,3) 0.35 ties with
    # (1,2,5,-,0) 1.4 * 0.25 = 0.35 and wins on the smaller m
    assert [r.arrangement.short() for r in b.top()] == \
        ["(1,1,5,-,-)", "(2,1,5,0,-)", "(2,1,5,1,-)", "(1,1,3,-,-)"]
    assert b.rank_of(A([1, 2, 5, None, 0])) == 5


def test_contradicted_gaps_have_zero_posterior(post):
    b = post.update(Obs(2, 1, 1, 1, None))          # two rows, apart
    assert b.rank_of(A([2, 1, 1, 0])) is None
    assert b.best() == A([2, 1, 1, 1])
    # one column shown: the column gap is open, both values survive and tie -> touching first
    t, a = b.rank_of(A([2, 2, 1, 1, 0])), b.rank_of(A([2, 2, 1, 1, 1]))
    assert t is not None and a == t + 1


def test_gaps_only_matter_with_two_rows_or_columns(post):
    b = post.update(Obs(1, 1, 1, 1, 1))             # gaps from one object mean nothing
    assert b.count == 195


def test_three_rows_are_as_many_as_fit_and_six_levels_are_five_or_more(post):
    b = post.update(Obs(4, 1, 6, 0, None))
    assert b.best() == A([2, 1, 5, 0])


def test_eight_columns_exceed_the_model(post):
    with pytest.raises(InferenceError) as e:
        post.update(Obs(1, 8, 1, None, 0))
    assert "8 columns are placed; the model allows at most 7" in str(e.value)


# -- ties ---------------------------------------------------------------------------------------
def test_ties_go_to_smaller_values(post):
    # everything with m = 6 is a zero cell: all tie on the prior, so the order is n, m, s, gaps
    b = post.update(specification=Specification({"m": 6}))
    assert [r.arrangement.short() for r in b.top()] == \
        ["(1,6,1,-,0)", "(1,6,1,-,1)", "(1,6,2,-,0)", "(1,6,2,-,1)"]
    p = [r.probability for r in b.top()]
    assert p[0] == p[1] == p[2] == p[3]


# -- direct specification -----------------------------------------------------------------------
def test_specification_removes_every_inconsistent_arrangement(post):
    s = Specification({"rows": 2, "columns": 2})
    b = post.update(specification=s)
    assert b.count == 5 * 4
    assert b.forced("rows") == 2 and b.forced("columns") == 2 and b.forced("stacks") is None
    assert b.best() == A([2, 2, 1, 0, 0])
    s.set("dm", 1)
    assert post.update(specification=s).best() == A([2, 2, 1, 0, 1])


def test_gap_specification_keeps_arrangements_without_that_gap(post):
    b = post.update(specification=Specification({"row_gap": 1}))
    assert b.rank_of(A([1, 1, 1])) == 1           # one row: no row gap to contradict
    assert b.rank_of(A([2, 1, 1, 0])) is None


def test_specification_and_placements_together(post):
    b = post.update(Obs(1, 2, 1, None, 0), Specification({"s": 2}))
    assert b.best() == A([1, 2, 2, None, 0])
    assert b.rank_of(A([1, 2, 1, None, 0])) is None


@pytest.mark.parametrize("spec,observed,message", [
    ({"m": 2}, Obs(1, 3, 1, None, 0),
     "columns is specified as 2, but 3 columns are already placed"),
    ({"n": 1}, Obs(2, 1, 1, 0, None), "rows is specified as 1, but 2 rows"),
    ({"s": 1}, Obs(1, 1, 2), "stacks is specified as 1, but 2 stacks"),
    ({"dm": 1}, Obs(1, 2, 1, None, 0),
     "column_gap is specified as apart, but the placed columns are touching"),
])
def test_specification_contradicting_placements_is_explained(post, spec, observed, message):
    with pytest.raises(InferenceError) as e:
        post.update(observed, Specification(spec))
    assert message in str(e.value)


@pytest.mark.parametrize("name,value,message", [
    ("m", 9, "columns (m) must be 1..7, got 9"),
    ("rows", 0, "rows (n) must be 1..2"),
    ("colour", 1, "unknown shelf parameter 'colour'"),
    ("dn", 3, "row_gap (d^n) must be 0..1"),
])
def test_bad_specification_values(name, value, message):
    with pytest.raises(ArrangementError) as e:
        Specification().set(name, value)
    assert message in str(e.value)


def test_top_four_shrinks_to_what_is_possible(post):
    b = post.update(specification=Specification({"n": 1, "m": 1, "s": 3}))
    assert [r.arrangement for r in b.top()] == [A([1, 1, 3])]
    assert b.top()[0].probability == pytest.approx(1.0)
