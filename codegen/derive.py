#!/usr/bin/env python3
"""Symbolic derivation of the flat maps (CasADi) -> IR, reference vectors and C baselines.

    python3 codegen/derive.py --out DIR

writes DIR/flat_maps.ir.json, DIR/reference_vectors.json and DIR/casadi_c/{flat_maps_casadi,
paper_literal}.{c,h}, after the numerical self-checks passed. Output is byte-identical across runs.
Exit status 0 on success; on any failure a message on stderr and status 1.
"""

import argparse
import hashlib
import os
import sys

# Called from cargo's build script: leave no __pycache__ in the source tree.
sys.dont_write_bytecode = True

HERE = os.path.dirname(os.path.abspath(__file__))
REPO_ROOT = os.path.dirname(HERE)
PINNED_CASADI = "3.8.2"


def source_sha256():
    """SHA-256 of every codegen/*.py, in sorted path order, each preceded by its repo path and a newline."""
    digest = hashlib.sha256()
    for name in sorted(n for n in os.listdir(HERE) if n.endswith(".py")):
        digest.update(f"codegen/{name}\n".encode("utf-8"))
        with open(os.path.join(HERE, name), "rb") as fh:
            digest.update(fh.read())
    return digest.hexdigest()


def _write(path, text):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", encoding="utf-8", newline="\n") as fh:
        fh.write(text)


def run(out_dir, report):
    try:
        import casadi as ca
    except ImportError as e:
        raise RuntimeError(f"cannot import CasADi ({e}); pip install -r codegen/requirements.txt") from e
    if ca.__version__ != PINNED_CASADI:
        raise RuntimeError(f"CasADi {ca.__version__} found, codegen/requirements.txt pins {PINNED_CASADI}")

    import baselines
    import reference
    import selfcheck
    import tape
    from contract import SIGNATURES
    from flatness import build_functions
    from literal import build_literal_functions

    functions = build_functions()
    literal_functions = build_literal_functions()
    sha = source_sha256()
    functions_ir = [tape.function_ir(sig, functions[sig.name]) for sig in SIGNATURES]
    cases = reference.build_cases(functions)
    errors = selfcheck.run_all(functions, literal_functions, cases)

    files = {
        "flat_maps.ir.json": tape.ir_text(functions_ir, ca.__version__, sha),
        "reference_vectors.json": reference.reference_text(cases, ca.__version__, sha),
    }
    # The C baselines are the benchmark's, of the paper's maps only.
    paper_functions = {name: functions[name] for name in literal_functions}
    for name, text in baselines.baseline_sources(paper_functions, literal_functions).items():
        files["casadi_c/" + name] = text
    for name, text in sorted(files.items()):
        _write(os.path.join(out_dir, name), text)

    if report:
        for sig, f in zip(SIGNATURES, functions_ir):
            n, t = tape.op_counts(f)
            if sig.name in literal_functions:
                ln, lt = tape.op_counts(tape.function_ir(sig, literal_functions[sig.name]))
                print(f"{f['name']}: {n} instructions, {t} transcendental (paper-literal: {ln}, {lt})")
            else:
                print(f"{f['name']}: {n} instructions, {t} transcendental")
        for check, err in errors.items():
            print(f"self-check {check}: max rel. error {err:.2e}")


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True, help="output directory (e.g. generated)")
    parser.add_argument("--report", action="store_true", help="print op counts and self-check errors")
    args = parser.parse_args(argv)
    sys.path.insert(0, HERE)
    try:
        run(args.out, args.report)
    except Exception as e:  # noqa: BLE001 - every failure becomes a message and exit status 1
        print(f"derive.py: {type(e).__name__}: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
