"""The command line against bad inputs: each answered with a located message, never a traceback.

Every case runs in-process through ``fosssim.cli.main``: any exception that escapes it
fails the test, and the message must name what is wrong where.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from fosssim.cli import main

_HEAD = ('<scene>\n  <duration time="1"/>\n  <integrator type="explicit-euler" dt="0.01"/>\n'
         '  <particle m="1" px="0" py="0" vx="0" vy="0" fixed="0"/>\n'
         '  <particle m="1" px="1" py="0" vx="0" vy="0" fixed="0"/>\n')


def _scene(body: str) -> str:
    return _HEAD + body + "\n</scene>\n"


# (scene text, words the error must contain). Line 6 is the first line after the head.
XML_CASES = {
    "edge j inf": (_scene('  <edge i="0" j="inf"/>'), ["bad.xml:6", "<edge> #0", "'j'", "finite"]),
    "edge j 1e400": (_scene('  <edge i="0" j="1e400"/>'), ["bad.xml:6", "'j'", "too large"]),
    "edge j -1e400": (_scene('  <edge i="0" j="-1e400"/>'), ["bad.xml:6", "'j'", "finite"]),
    "edge j nan": (_scene('  <edge i="0" j="nan"/>'), ["bad.xml:6", "'j'", "finite"]),
    "spring edge -inf": (_scene('  <edge i="0" j="1"/>\n  <springforce edge="-inf" k="1" l0="1"/>'),
                         ["bad.xml:7", "<springforce> #0", "'edge'", "finite"]),
    "spring edge infinity": (_scene('  <edge i="0" j="1"/>\n  <springforce edge="Infinity" k="1" l0="1"/>'),
                             ["bad.xml:7", "'edge'", "finite"]),
    "underscore digits": (_scene('  <edge i="0" j="1_0"/>'), ["bad.xml:6", "'j'", "'_'"]),
    "underscore mass": (_scene('  <particle m="1_000" px="0" py="0" vx="0" vy="0" fixed="0"/>'),
                        ["bad.xml:6", "<particle> #2", "'m'", "'_'"]),
    "full-width digits": (_scene('  <particle m="\uff11" px="0" py="0" vx="0" vy="0" fixed="0"/>'),
                          ["bad.xml:6", "'m'", "ASCII"]),
    "arabic-indic digits": (_scene('  <edge i="0" j="\u0661"/>'), ["bad.xml:6", "'j'", "ASCII"]),
    "hex": (_scene('  <edge i="0" j="0x1"/>'), ["bad.xml:6", "'j'", "expected a number"]),
    "huge whole": (_scene('  <edge i="0" j="1e300"/>'), ["bad.xml:6", "'j'"]),
    "dt overflow": (_HEAD.replace('dt="0.01"', 'dt="1e999"') + "</scene>",
                    ["bad.xml:3", "<integrator>", "'dt'", "too large"]),
    "duration inf": (_HEAD.replace('time="1"', 'time="inf"') + "</scene>",
                     ["bad.xml:2", "<duration>", "finite"]),
    "maxiters inf": (_scene('  <collision type="hybrid" maxiters="inf"/>'),
                     ["bad.xml:6", "<collision>", "'maxiters'", "finite"]),
    "color 1e400": (_scene('  <particlecolor i="0" r="1e400" g="0" b="0"/>'),
                    ["bad.xml:6", "<particlecolor>", "'r'"]),
    "long number": (_scene('  <edge i="0" j="' + "1" * 5000 + '"/>'), ["bad.xml:6", "'j'", "characters"]),
    "not closed": (_HEAD, ["bad.xml", "never closed"]),
    "empty": ("", ["no <scene> element"]),
}


@pytest.mark.parametrize("text, words", list(XML_CASES.values()), ids=list(XML_CASES))
def test_bad_xml_scenes_are_located_scene_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                 text: str, words: list[str]) -> None:
    p = tmp_path / "bad.xml"
    p.write_text(text, encoding="utf-8")
    assert main(["run", str(p), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("fosssim: error"), err
    assert "Traceback" not in err
    for w in words:
        assert w in err, (w, err)


JSON_CASES = {
    "nested 100,000 deep": ("[" * 100_000 + "]" * 100_000, ["deep.json", "nested too deeply"]),
    "objects nested deep": ('{"a":' * 50_000 + "1" + "}" * 50_000, ["deep.json", "nested too deeply"]),
    "huge integer": ('{"particles": [], "duration": ' + "9" * 5000 + "}", ["deep.json"]),
    "NaN literal": ('{"duration": NaN}', ["deep.json", "duration"]),
    "Infinity dt": ('{"integrator": {"type": "explicit-euler", "dt": Infinity}}', ["deep.json", "dt"]),
    "not an object": ("[1, 2]", ["deep.json", "JSON object"]),
}


@pytest.mark.parametrize("text, words", list(JSON_CASES.values()), ids=list(JSON_CASES))
def test_bad_json_scenes_are_scene_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                          text: str, words: list[str]) -> None:
    p = tmp_path / "deep.json"
    p.write_text(text)
    assert main(["run", str(p), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    for w in words:
        assert w in err, (w, err)


def test_each_kind_of_warning_is_said_once_with_a_count(tmp_path: Path,
                                                        capsys: pytest.CaptureFixture[str]) -> None:
    p = tmp_path / "noisy.xml"
    p.write_text(_HEAD + "<foo>" * 200_000 + "</foo>" * 200_000 + "\n<bar/>\n<bar/>\n"
                 '<springforce edge="0" k="1" l0="1" colour="red"/>\n<edge i="0" j="1"/>\n</scene>')
    assert main(["run", str(p), "--quiet", "--duration", "0.01"]) == 0
    warnings = [w for w in capsys.readouterr().err.splitlines() if "warning" in w]
    assert len(warnings) == 3, warnings
    assert "noisy.xml:6: unknown element <foo> is ignored (and 199,999 more like it" in warnings[0]
    assert "<bar> is ignored (and 1 more like it, the last at line 8)" in warnings[1]
    assert "'colour' is not used" in warnings[2] and "more like it" not in warnings[2]


@pytest.mark.parametrize("argv, usage", [
    (["run", "x.xml", "--frobnicate"], "usage: fosssim run "),
    (["grade", "x.xml", "y.bin", "--frobnicate"], "usage: fosssim grade "),
    (["mesh", "disc", "-o", "d.xml", "--frobnicate"], "usage: fosssim mesh disc "),
    (["convert", "a.xml", "b.json", "--frobnicate"], "usage: fosssim convert "),
])
def test_an_unknown_option_shows_its_commands_usage(capsys: pytest.CaptureFixture[str],
                                                   argv: list[str], usage: str) -> None:
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith(usage), err
    assert "unrecognized arguments: --frobnicate" in err


@pytest.mark.parametrize("argv, words", [
    (["mesh", "polygon", "--points", "0,0 1,0 1,1", "--spacing", "1e-5"],
     ["--spacing: would make 11,547,", "particles; the limit is 50,000", "--max-particles"]),
    (["mesh", "disc", "--rings", "2000"], ["--rings: would make 12,006,001 particles"]),
    (["mesh", "rod", "--points", "0,0 1,0", "--segments", "10000000"],
     ["--segments: would make 10,000,001 particles"]),
    (["mesh", "rectangle", "--cells", "100000x100000"], ["--cells: would make 10,000,200,001"]),
    (["mesh", "rectangle", "--cells", "10x10", "--max-particles", "100"],
     ["--cells: would make 121 particles; the limit is 100"]),
    (["mesh", "rectangle", "--max-particles", "0"], ["--max-particles must be at least 1"]),
])
def test_mesh_refuses_bodies_over_the_limit_before_any_work(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str], words: list[str]) -> None:
    out = tmp_path / "big.xml"
    assert main([*argv, "-o", str(out)]) == 2
    err = capsys.readouterr().err
    for w in words:
        assert w in err, (w, err)
    assert not out.exists()


def test_mesh_limit_can_be_raised(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "ok.xml"
    assert main(["mesh", "rectangle", "--cells", "10x10", "--max-particles", "121", "-o", str(out)]) == 0
    assert "121 particles" in capsys.readouterr().out
