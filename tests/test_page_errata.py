"""AppTest: the errata page says what the thesis's two machines were and what the consistent one is."""

from tests.conftest import app, html_tables, no_exception


def test_errata_page_states_the_two_machines_and_the_consistent_one():
    at = app("pages/errata.py")
    no_exception(at)
    machine = html_tables(at)[-1]
    assert machine.loc["mass with rider", "as published: chapter 1 (Table 5)"] == "260.0 kg"
    assert machine.loc["mass with rider", "corrected: the consistent machine"] == "248.2 kg"
    assert machine.loc["centre of gravity height", "corrected: the consistent machine"] == "0.598 m"
    assert machine.loc["rear wheel radius", "as published: chapter 1 (Table 5)"] == "0.3160 m"
    assert machine.loc["rear wheel radius", "corrected: the consistent machine"].startswith("0.3149 m")
    text = " ".join(m.value for m in at.markdown)
    # Table 4's threshold on Table 5's machine, and the corrected one on the consistent machine.
    assert "published wheelie threshold (Table 4, Table 5's machine) is 2678 N, the corrected one 2421 N" in text


def test_errata_table_has_the_vehicle_balance_row():
    at = app("pages/errata.py")
    df = at.table[0].value
    pub = float(df.loc["8. Vehicle balance", "as published"])
    cor = float(df.loc["8. Vehicle balance", "corrected"])
    # The published balance carries only the rear assembly's weight between the wheels: less rear load.
    assert pub < cor
