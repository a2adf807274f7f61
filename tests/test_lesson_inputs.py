"""The chapters' lesson calls refuse what they cannot use with a ValueError naming the parameter,
before anything is glued or computed (never an AttributeError or TypeError from deep inside)."""

import pytest

import gravalign as ga

EXP = ga.Experiment.paper()


def _table():
    return ga.realins.AidTable(rows=(), hours=(1.0, 24.0), sigma_f=1e-6, rank_dps=None, seconds=0.0)


CASES = [
    ("name", lambda: ga.lessons.show.value(3, 1.0)),
    ("name", lambda: ga.lessons.show.value("", 1.0)),
    ("v", lambda: ga.lessons.show.value("k", [1, 2])),
    ("v", lambda: ga.lessons.show.value("k", True)),
    ("named", lambda: ga.lessons.show.values([("k", 1.0)])),
    ("name", lambda: ga.lessons.show.values({"k": 1.0, 3: 2.0})),
    ("text", lambda: ga.lessons.show.markdown(5)),
    ("fig", lambda: ga.lessons.show.figure("k", "not a figure")),
    ("exp", lambda: ga.lessons.kalman.run("paper")),
    ("dm", lambda: ga.lessons.kalman.consistency_figure("dm", EXP)),
    ("exp", lambda: ga.lessons.kalman.consistency_figure(ga.discrete_model(EXP), "exp")),
    ("exp", lambda: ga.lessons.kalman.latitude_sweeps([10.0], "exp")),
    ("latitudes", lambda: ga.lessons.kalman.latitude_sweeps([100.0], EXP)),
    ("hours", lambda: ga.lessons.kalman.grades(hours=-1.0)),
    ("steps", lambda: ga.lessons.kalman.precision_table(EXP, steps=0)),
    ("table", lambda: ga.lessons.real_ins.gnss_numbers("table")),
    ("hours", lambda: ga.lessons.real_ins.gnss_numbers(_table(), hours=6.0)),
    ("hours", lambda: ga.lessons.real_ins.gnss_numbers(_table(), hours="24")),
    ("studies", lambda: ga.lessons.real_ins.prior_echo_table(EXP)),
    ("studies", lambda: ga.lessons.real_ins.design_figure(None, _table())),
    ("table", lambda: ga.lessons.real_ins.plain_answer_numbers(ga.lessons.real_ins.Studies(EXP), "table")),
    ("studies", lambda: ga.lessons.real_ins.divergence_table({})),
    ("exp", lambda: ga.lessons.real_ins.eigen_table("paper")),
    ("exp", lambda: ga.lessons.real_ins.ambiguity_figure("paper")),
]


@pytest.mark.parametrize("param, call", CASES, ids=[f"{i}-{p}" for i, (p, _) in enumerate(CASES)])
def test_a_lesson_call_refuses_a_bad_input_by_name(param, call):
    with pytest.raises(ValueError, match=rf"^{param}(\[\d+\])? must"):
        call()


def test_the_table_times_are_accepted():
    # the refusal above is not a blanket one: a time the table holds passes the check (and then
    # meets the empty table, which has no GNSS-only row to read)
    with pytest.raises(ValueError, match="variant"):
        ga.lessons.real_ins.gnss_numbers(_table(), hours=24)
