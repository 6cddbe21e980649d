"""``nldyn validate``: the analysers against the literature; exit code 1 if any case fails."""

from __future__ import annotations

from .common import examples


def add_parser(sub) -> None:
    p = sub.add_parser("validate", help="run the analysers on reference cases from the literature (pass/fail)",
                       description="Run the analysers on reference cases with published or closed-form values (the "
                       "Lorenz exponent, the linear oscillator, Duffing cases, the Mathieu threshold, ...) and print "
                       "for each the expected value and its source, the value found, the tolerance and pass or fail; "
                       "exit status 1 if any case fails.",
                       epilog=examples("nldyn validate", "nldyn validate --csv validate.csv"))
    p.add_argument("--csv", default=None, help="also write the table to this CSV file")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..validation import run_all, table

    outcomes = run_all()
    df = table(outcomes)
    with __import__("pandas").option_context("display.max_colwidth", 70, "display.width", 250):
        print(df.drop(columns=["source"]).to_string(index=False))
    print()
    for o in outcomes:
        print(f"  {o.case.name}: {o.case.source}")
    failed = [o for o in outcomes if not o.passed]
    print(f"\n{len(outcomes) - len(failed)} of {len(outcomes)} cases pass")
    if args.csv:
        df.to_csv(args.csv, index=False)
    return 1 if failed else 0
