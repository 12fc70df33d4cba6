"""Every pipeline rule that runs a job declares what the job needs (workflow/rules/common.smk).

A job's ``threads:``, its ``resources:`` (``mem_mb`` and ``runtime``, which SLURM gets as
--mem and --time), its ``benchmark:`` file (wall time and memory, BENCHMARKS.md) and its
``log:``. A rule without an action only collects targets and must be a local rule.
"""

import re
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SNAKEFILES = [REPO / "Snakefile", *sorted((REPO / "workflow" / "rules").glob("*.smk"))]

#: Directives that run something: a rule with one of them is a job.
ACTIONS = frozenset({"shell", "script", "run", "notebook", "wrapper", "cwl", "template_engine"})

#: What every job declares, and the resources among them.
REQUIRED = ("threads", "resources", "benchmark", "log")
RESOURCES = ("mem_mb", "runtime")

RULE = re.compile(r"^(?:rule|checkpoint)\s+(\w+)\s*:", re.MULTILINE)
DIRECTIVE = re.compile(r"^    (\w+):")
RESOURCE = re.compile(r"^        (\w+)\s*=")


def rules(text):
    """{rule name: {directive: lines of its body}} of a Snakefile's text.

    A rule's block runs from its ``rule NAME:`` line to the next line that is not indented;
    a directive is a line indented by four spaces ending its name with a colon.
    """
    out = {}
    for match in RULE.finditer(text):
        body = []
        for line in text[match.end() :].splitlines()[1:]:
            if line and not line[0].isspace() and not line.startswith("#"):
                break
            body.append(line)
        directives, current = {}, None
        for line in body:
            found = DIRECTIVE.match(line)
            if found:
                current = directives.setdefault(found.group(1), [])
            elif current is not None:
                current.append(line)
        out[match.group(1)] = directives
    return out


def local_rules(text):
    """Names listed by the ``localrules:`` statements of a Snakefile's text."""
    names = set()
    for match in re.finditer(r"^localrules:(.*(?:\n[ \t]+.*)*)", text, re.MULTILINE):
        names.update(re.findall(r"\w+", match.group(1)))
    return names


def problems(text):
    """What each rule of a Snakefile's text lacks, as ``"rule: missing ..."`` lines."""
    out = []
    local = local_rules(text)
    for name, directives in rules(text).items():
        if not ACTIONS & set(directives):
            if name not in local:
                out.append(f"{name}: no action and not a local rule")
            continue
        missing = [key for key in REQUIRED if key not in directives]
        declared = {
            found.group(1)
            for line in directives.get("resources", [])
            if (found := RESOURCE.match(line))
        }
        missing += [f"resources.{key}" for key in RESOURCES if key not in declared]
        if missing:
            out.append(f"{name}: missing {', '.join(missing)}")
    return out


def all_text():
    """The Snakefile and every rule file, as one text (the localrules are in the Snakefile)."""
    return "\n".join(path.read_text() for path in SNAKEFILES)


def test_the_parser_sees_the_workflow():
    # A parser that missed the rules would pass the next test vacuously.
    found = rules(all_text())
    for name in ("all", "model", "simulate_block", "sensitivity", "plot_sensitivity", "summary"):
        assert name in found
    assert set(found["model"]) == {
        "output",
        "params",
        "log",
        "benchmark",
        "threads",
        "resources",
        "conda",
        "shell",
    }
    assert local_rules(all_text()) == {"all", "plots"}


def test_every_job_declares_threads_resources_benchmark_and_log():
    assert problems(all_text()) == []


def test_a_job_without_resources_is_seen():
    rule = (
        "rule example:\n"
        "    output:\n"
        '        "out.txt",\n'
        "    log:\n"
        '        "logs/example.log",\n'
        "    threads: 1\n"
        "    resources:\n"
        "        mem_mb=1000,\n"
        "    shell:\n"
        '        "touch {output}"\n'
    )
    assert problems(rule) == ["example: missing benchmark, resources.runtime"]
    assert problems("rule collect:\n    input:\n        'a',\n") == [
        "collect: no action and not a local rule"
    ]
    assert problems("localrules: collect\n\n\nrule collect:\n    input:\n        'a',\n") == []
