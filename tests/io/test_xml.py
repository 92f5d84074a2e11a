"""The lenient XML reader, the writer, and the clear errors of bad scenes."""

from __future__ import annotations

from pathlib import Path

import pytest

from fosssim.io import load_scene
from fosssim.io.json import parse_scene_json, scene_to_json
from fosssim.io.xml import parse_scene, read_scene, scene_to_xml
from fosssim.scene import SceneError
from helpers import error_of, line_of
from oracle import oracle_cases, oracle_path

GOOD = """<scene>
  <description text="two particles"/>
  <duration time="2.0"/>
  <integrator type="symplectic-euler" dt="0.01"/>
  <particle m="1.0" px="-1.0" py="0.0" vx="0.0" vy="0.5" fixed="0" radius="0.2"/>
  <particle m="2.0" px="1.0" py="0.0" vx="0.0" vy="-0.5" fixed="1"/>
  <edge i="0" j="1"/>
  <springforce edge="0" k="10" l0="1.5"/>
  <simplegravity fx="0" fy="-9.8"/>
</scene>
"""


def test_reads_attributes_and_fills_defaults() -> None:
    s = parse_scene(GOOD)
    assert s.description == "two particles"
    assert s.num_steps == 200
    assert s.particles[0].radius == 0.2 and s.particles[1].radius == 0.1
    assert s.particles[1].fixed and not s.particles[0].fixed
    assert s.edges[0].radius == 0.015
    assert s.forces[0].params == {"edge": 0, "k": 10.0, "l0": 1.5, "b": 0.0}
    assert s.maxsimfreq == 100.0 and s.collision is None


def test_lenient_like_the_original() -> None:
    quirky = GOOD.replace('vx="0.0" vy="0.5"', 'vx="0.0"vy="0.5"').replace(
        'px="-1.0"', 'px = " -1.0"').replace("<scene>", "<!-- a comment -->\n<scene>\n<!-- x -->")
    s = parse_scene(quirky)
    assert s.particles[0].px == -1.0 and s.particles[0].vy == 0.5


def test_steps_are_ceil_of_duration_over_dt() -> None:
    s = parse_scene(GOOD.replace('time="2.0"', 'time="1.005"'))
    assert s.num_steps == 101  # ceil(100.5)
    s = parse_scene(GOOD.replace('time="2.0"', 'time="0.3"').replace('dt="0.01"', 'dt="0.1"'))
    assert s.num_steps == 3  # 0.3/0.1 = 2.9999999999999996 in float64 -> 3


def test_xml_and_json_round_trips_are_lossless() -> None:
    s = parse_scene(GOOD)
    assert parse_scene(scene_to_xml(s)) == s
    assert parse_scene_json(scene_to_json(s)) == s


@pytest.mark.parametrize("rel", oracle_cases("t1m1", "t1m2", "t1m3", "t1m3_optional", "t2m1",
                                             "t2m2", "t2m3", "t4m1"))
def test_every_course_scene_loads_and_round_trips(rel: str, tmp_path: Path) -> None:
    path = oracle_path(rel)
    s = read_scene(path)
    assert len(s.particles) > 0
    (tmp_path / "a.json").write_text(scene_to_json(s))
    (tmp_path / "a.xml").write_text(scene_to_xml(s))
    assert load_scene(tmp_path / "a.json") == s
    assert load_scene(tmp_path / "a.xml") == s


BAD = [
    # (what, old, new, element, attribute, words in the message)
    ("missing attribute", 'm="2.0" ', "", "particle", "m", "missing"),
    ("non-numeric", 'k="10"', 'k="ten"', "springforce", "k", "expected a number"),
    ("particle index", '<edge i="0" j="1"/>', '<edge i="0" j="7"/>', "edge", "j", "out of range"),
    ("missing edge", 'edge="0" k', 'edge="3" k', "springforce", "edge", "edge 3"),
    ("mass <= 0", 'm="2.0"', 'm="-2.0"', "particle", "m", "> 0"),
    ("dt <= 0", 'dt="0.01"', 'dt="0"', "integrator", "dt", "positive"),
    ("unknown integrator", "symplectic-euler", "verlet", "integrator", "type", "unknown integrator"),
    ("fixed not 0/1", 'fixed="1"', 'fixed="yes"', "particle", "fixed", "0 or 1"),
]


@pytest.mark.parametrize("what,old,new,element,attribute,words", BAD, ids=[b[0] for b in BAD])
def test_bad_input_names_file_line_element_attribute(what: str, old: str, new: str, element: str,
                                                     attribute: str, words: str) -> None:
    text = GOOD.replace(old, new, 1)
    assert text != GOOD
    err = error_of(text)
    p = err.problems[0]
    assert (p.file, p.kind, p.attribute) == ("bad.xml", element, attribute), str(err)
    needle = new if new else "<particle m=\"1.0\""
    if what == "missing attribute":
        needle = 'px="1.0"'
    assert p.line == line_of(text, needle.split()[0] if what != "missing attribute" else needle)
    assert words in p.message, str(err)
    assert f"bad.xml:{p.line}" in str(err) and f"<{element}>" in str(err)


def test_every_problem_is_reported_at_once() -> None:
    text = GOOD.replace('m="2.0"', 'm="0"').replace('dt="0.01"', 'dt="-1"')
    err = error_of(text)
    assert {(p.kind, p.attribute) for p in err.problems} == {("particle", "m"), ("integrator", "dt")}


def test_unreadable_values_and_broken_rules_are_reported_together() -> None:
    # A value that is not a number, a missing element, a negative mass, an edge to nowhere.
    text = ('<scene>\n<particle m="-1" px="0" py="0" vx="0" vy="0" fixed="0"/>\n'
            '<particle m="1" px="x" py="0" vx="0" vy="0" fixed="0"/>\n'
            '<edge i="0" j="3"/>\n<duration time="abc"/>\n</scene>\n')
    err = error_of(text)
    got = [(p.kind, p.index, p.attribute, p.line) for p in err.problems]
    assert sorted(got, key=str) == sorted([
        ("particle", 1, "px", 3), ("duration", None, "time", 5), ("integrator", None, None, 1),
        ("particle", 0, "m", 2), ("edge", 0, "j", 4)], key=str), got
    # The unreadable px (NaN stand-in) and duration are reported once, as unreadable.
    assert sum(p.kind == "duration" for p in err.problems) == 1
    assert sum(p.kind == "particle" and p.index == 1 for p in err.problems) == 1


@pytest.mark.parametrize("text,words", [
    (GOOD.replace("</scene>", ""), "never closed"),
    (GOOD.replace('<edge i="0" j="1"/>', '<edge i="0" j="1"'), "expected name=\"value\""),
    (GOOD.replace('k="10"', "k=10"), "expected name=\"value\""),
    (GOOD.replace("<!--", "").replace("</scene>", "</scen>"), "does not match"),
    (GOOD.replace("<scene>", "<scene><!-- open"), "never closed"),
    ("", "no <scene> element"),
    ("<particles/>", "root element must be <scene>"),
], ids=["unclosed root", "unclosed tag", "unquoted value", "mismatched close", "open comment",
        "empty", "wrong root"])
def test_malformed_xml(text: str, words: str) -> None:
    err = error_of(text)
    assert words in str(err)
    assert err.problems[0].line is not None and err.problems[0].file == "bad.xml"


def test_other_themes_elements_are_refused_in_a_particle_system() -> None:
    # <simtype type="rigid-body"> makes it a rigid-body document: it lacks that kind's step
    err = error_of(GOOD.replace("<scene>", '<scene>\n<simtype type="rigid-body"/>'))
    assert "no <rigidbodyintegrator> element" in str(err)
    err = error_of(GOOD.replace("</scene>", '<rigidbody p="0"/>\n</scene>'))
    assert "belongs to rigid-body scenes" in str(err) and "not to a particle system" in str(err)


def test_unknown_elements_warn_and_are_ignored() -> None:
    warnings: list[str] = []
    s = parse_scene(GOOD.replace("</scene>", '<sparkles n="3"/>\n</scene>'), "w.xml",
                    warnings.append)
    assert len(s.particles) == 2
    assert warnings and "unknown element <sparkles>" in warnings[0] and "w.xml:" in warnings[0]


def test_missing_file_is_a_scene_error(tmp_path: Path) -> None:
    with pytest.raises(SceneError, match="cannot read"):
        read_scene(tmp_path / "nope.xml")


def test_plain_tags_read_as_the_careful_reader_reads_them(monkeypatch: pytest.MonkeyPatch) -> None:
    """The one-line fast way (`_PLAIN_TAG`) gives the careful reader's elements, lines and
    all, on tags of every spelling: spaces, tabs and newlines, quotes, repeated attributes,
    '=' and '>' in values, rigid bodies' repeated p, unclosed tags."""
    import random

    import fosssim.io.xml as X

    rng = random.Random(4167)
    names = ["particle", "edge", "rigidbody", "springforce", "x.y-z:w"]
    values = ["1", "-2.5e3", "a=b", "x>y", "", "two words", "q'uote", 'q"uote', "line\nbreak",
              "cr\rlf", "no\xa0break"]
    gaps = [" ", "  ", "\t", "\n", " \n  ", "\r\n", "\xa0", "\x0c"]

    def tag() -> str:
        name = rng.choice(names)
        out = "<" + name
        for _ in range(rng.randint(0, 4)):
            value = rng.choice(values)
            quote = "'" if '"' in value or ("'" not in value and rng.random() < 0.3) else '"'
            gap = rng.choice(gaps) if rng.random() < 0.95 else ""
            out += gap + rng.choice(["m", "px", "p", "i", "j"]) + rng.choice(["", " ", "\t"]) + "="
            out += rng.choice(["", " "]) + quote + value + quote
        end = rng.choice(["/>", " />", "\n/>", ">", "\t>"])
        closing = f"</{name}>" if end.endswith(">") and not end.endswith("/>") else ""
        return out + end + (closing if rng.random() < 0.97 else "")

    def tokens(text: str) -> object:
        try:
            return X._Tokens(text, "f.xml").elements()
        except SceneError as exc:
            return str(exc)

    plain_used = 0
    real_plain = X._PLAIN_TAG

    class Counting:
        @staticmethod
        def match(text: str, pos: int) -> object:
            nonlocal plain_used
            m = real_plain.match(text, pos)
            plain_used += m is not None
            return m

    never = type("Never", (), {"match": staticmethod(lambda *a: None)})
    outcomes = set()
    for _ in range(500):
        body = "".join(tag() + rng.choice(["\n", "", "  "]) for _ in range(rng.randint(1, 6)))
        text = "<scene>\n" + body + "\n</scene>\n"
        with monkeypatch.context() as m:
            m.setattr(X, "_PLAIN_TAG", Counting)
            fast = tokens(text)
        with monkeypatch.context() as m:
            m.setattr(X, "_PLAIN_TAG", never)
            assert fast == tokens(text), text
        outcomes.add(type(fast))
    assert outcomes == {tuple, str} and plain_used > 500  # both read, and the fast way taken
