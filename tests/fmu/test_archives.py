"""Untrusted SSP and FMU archives: crafted archives are refused, nothing is written outside, normal ones run.

Each crafted archive goes through the function that meets it in use: an SSP
through :func:`read_system` (and the CLI), an FMU through :class:`FmuSlave`
(and the local backend's :func:`railrough_build`), a bare archive through
:func:`extract`.  Every refusal must name the archive and the entry, and the
folder that holds the destination must be as it was but for the destination.
"""

import ast
import io
import stat
import struct
import zipfile
from pathlib import Path

import pytest

SMALL_GRID = 64  # the small grid of the shared fixtures (tests/conftest.py)
from railrough.orchestrator.cosim.archives import (MAX_ENTRIES, MAX_RATIO, RATIO_ABOVE, Archive, ArchiveRefused, extract,
                                             parse_xml)
from railrough.orchestrator.app.slaves import FmuRefused, FmuSlave, railrough_build
from railrough.orchestrator.cli import main
from railrough.orchestrator.app.runner import export_ssp, run
from railrough.orchestrator.app.system import read_system

N = SMALL_GRID
BOMB = 64 * 1024 ** 2  # zeros: deflate makes ~64 KiB of them, a ratio near 1000

SSD = (b'<?xml version="1.0" encoding="UTF-8"?>\n'
       b'<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" '
       b'version="1.0" name="crafted"><ssd:System name="crafted"/></ssd:SystemStructureDescription>')
LAUGHS = (b'<?xml version="1.0"?>\n<!DOCTYPE lolz [\n<!ENTITY lol "lol">\n'
          + b"".join(f'<!ENTITY lol{i} "{("&lol" + (str(i - 1) if i > 1 else "") + ";") * 10}">\n'.encode()
                     for i in range(1, 10))
          + b']>\n<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" '
            b'version="1.0" name="&lol9;"/>')


def _entry(name: str, data: bytes = b"x", *, link: bool = False, method: int = zipfile.ZIP_DEFLATED):
    info = zipfile.ZipInfo(name)
    info.compress_type = method
    info.create_system = 3
    info.external_attr = ((stat.S_IFLNK | 0o777) if link else (stat.S_IFREG | 0o644)) << 16
    return info, data


def _zip(path: Path, entries) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(path, "w") as zf:
        for info, data in entries:
            zf.writestr(info, data)
    return path


@pytest.fixture(scope="module")
def vehicle(fmu_dir) -> Path:
    """The built VehicleCreepage FMU that the crafted FMUs start from."""
    return fmu_dir / "VehicleCreepage.fmu"


def _fmu(vehicle: Path, path: Path, extra=(), edit=None) -> Path:
    """``vehicle`` (an FMU) with ``extra`` entries and ``edit`` applied to its modelDescription.xml."""
    with zipfile.ZipFile(vehicle) as zf:
        members = [(i.filename, zf.read(i)) for i in zf.infolist()]
    if edit:
        members = [(n, edit(d) if n == "modelDescription.xml" else d) for n, d in members]
    return _zip(path, [_entry(n, d) for n, d in members] + list(extra))


def _ssp(path: Path, extra=(), ssd: bytes = SSD) -> Path:
    return _zip(path, [_entry("SystemStructure.ssd", ssd), *extra])


def _patch_sizes(path: Path, name: str, *, compressed: int | None = None, size: int | None = None) -> Path:
    """Overwrite the sizes an entry declares in its local header and in the central directory."""
    raw = bytearray(path.read_bytes())
    key = name.encode()
    for signature, at in ((b"PK\x03\x04", 18), (b"PK\x01\x02", 20)):
        pos = raw.find(signature)
        while pos >= 0:
            start = pos + (30 if signature == b"PK\x03\x04" else 46)
            if raw[start:start + len(key)] == key:
                if compressed is not None:
                    raw[pos + at:pos + at + 4] = struct.pack("<I", compressed)
                if size is not None:
                    raw[pos + at + 4:pos + at + 8] = struct.pack("<I", size)
            pos = raw.find(signature, pos + 4)
    path.write_bytes(bytes(raw))
    return path


def _tree(folder: Path, skip: Path) -> set[Path]:
    return {p for p in folder.rglob("*") if not p.is_relative_to(skip)}


# ------------------------------------------------------ crafted archives ----

SECRET = "railrough-test-secret"


def _craft(kind: str, attack: str, tmp: Path, vehicle: Path) -> tuple[Path, str, str]:
    """(archive, the entry its refusal names, words of its message) for one attack on one kind."""
    where = tmp / "crafted" / f"{attack}.{kind}"
    names = {
        "dotdot": ("../../escaped.txt", "has a '..' part"),
        "absolute": (str(tmp / "box" / "absolute.txt"), "is an absolute path"),
        "backslash": ("..\\..\\escaped.txt", "has a backslash in its name"),
        "drive": ("C:/escaped.txt", "starts with a Windows drive"),
    }
    if attack in names:
        name, words = names[attack]
        extra = [_entry(name, b"escaped")]
    elif attack == "symlink":
        name, words = "resources/link", "is a symbolic link"
        extra = [_entry(name, str(tmp / "box" / "target.txt").encode(), link=True)]
    elif attack == "entries":
        with zipfile.ZipFile(vehicle) as zf:
            own = len(zf.infolist())
        count = MAX_ENTRIES + 1 - (1 if kind == "ssp" else own)
        extra = [_entry(f"resources/many/{i}.txt", b"") for i in range(count)]
        name, words = extra[-1][0].filename, f"more than the limit of {MAX_ENTRIES}"
    elif attack == "bomb":
        name, words = "resources/zeros.bin", f"more than the ratio limit of {MAX_RATIO}"
        extra = [_entry(name, bytes(BOMB))]
    else:
        raise ValueError(attack)
    archive = _fmu(vehicle, where, extra) if kind == "fmu" else _ssp(where, extra)
    return archive, name, words


def _open(kind: str, archive: Path, dest: Path):
    if kind == "ssp":
        return read_system(archive, dest)
    return FmuSlave("crafted", archive, dest)


def _refused(kind: str, archive: Path, dest: Path, entry: str, words: str) -> ArchiveRefused:
    box = dest.parent
    box.mkdir(parents=True, exist_ok=True)
    (box / "sentinel.txt").write_text("kept")
    top = box.parent
    before = _tree(top, dest)
    with pytest.raises(ArchiveRefused) as err:
        _open(kind, archive, dest) if kind in ("ssp", "fmu") else extract(archive, dest)
    message = str(err.value)
    assert message.startswith(f"{archive}: entry {entry!r} ") and words in message and message.endswith("; refused")
    assert err.value.archive == str(archive) and err.value.entry == entry
    assert _tree(top, dest) == before
    assert (box / "sentinel.txt").read_text() == "kept"
    assert not list(top.rglob("escaped.txt")) and not list(top.rglob("absolute.txt"))
    return err.value


ATTACKS = ["dotdot", "absolute", "symlink", "backslash", "drive", "entries", "bomb"]


@pytest.mark.parametrize("kind", ["ssp", "fmu"])
@pytest.mark.parametrize("attack", ATTACKS)
def test_crafted_archives_of_each_kind_are_refused_naming_archive_and_entry(tmp_path, kind, attack, vehicle):
    archive, entry, words = _craft(kind, attack, tmp_path, vehicle)
    _refused(kind, archive, tmp_path / "box" / "dest", entry, words)
    assert not (tmp_path / "box" / "dest").exists() or not any((tmp_path / "box" / "dest").rglob("*.txt"))


def test_a_bomb_within_the_ratio_is_held_to_the_size_limit_and_the_limits_are_arguments(tmp_path):
    bomb = _zip(tmp_path / "a" / "bomb.zip", [_entry("zeros.bin", bytes(BOMB))])
    dest = tmp_path / "box" / "dest"
    _refused("zip", bomb, dest, "zeros.bin", f"more than the ratio limit of {MAX_RATIO}")
    with pytest.raises(ArchiveRefused, match="brings the declared uncompressed size past the limit of 16777216 bytes"):
        extract(bomb, dest, max_ratio=10 ** 6, max_bytes=16 * 1024 ** 2)
    assert not dest.exists()  # refused on opening, before any byte is written
    with pytest.raises(ArchiveRefused, match="is one of 1 entries, more than the limit of 0"):
        extract(bomb, dest, max_entries=0)
    assert extract(bomb, dest, max_ratio=10 ** 6) == dest.resolve()
    assert (dest / "zeros.bin").stat().st_size == BOMB


def test_small_entries_are_not_held_to_the_ratio(tmp_path):
    padding = _zip(tmp_path / "a" / "padding.zip", [_entry("blank.txt", b" " * RATIO_ABOVE)])
    assert extract(padding, tmp_path / "dest") and (tmp_path / "dest" / "blank.txt").stat().st_size == RATIO_ABOVE


def test_a_declared_compressed_size_that_lies_is_refused(tmp_path, vehicle):
    """A bomb that declares 1 MiB of compressed data (ratio 64) but occupies ~64 KiB of the file."""
    archive = _patch_sizes(_fmu(vehicle, tmp_path / "a" / "liar.fmu", [_entry("resources/zeros.bin", bytes(BOMB))]),
                           "resources/zeros.bin", compressed=1024 ** 2)
    _refused("fmu", archive, tmp_path / "box" / "dest", "resources/zeros.bin", "its declared size lies")


def test_a_declared_uncompressed_size_that_lies_is_refused_and_its_partial_file_removed(tmp_path):
    """A bomb that declares 1,000 bytes: no more than those are produced, and the check sum fails."""
    archive = _patch_sizes(_ssp(tmp_path / "a" / "liar.ssp", [_entry("resources/zeros.bin", bytes(BOMB))]),
                           "resources/zeros.bin", size=1000)
    dest = tmp_path / "box" / "dest"
    _refused("zip", archive, dest, "resources/zeros.bin", "the archive is damaged (Bad CRC-32")
    assert not (dest / "resources" / "zeros.bin").exists()
    with Archive(archive) as opened:
        with pytest.raises(ArchiveRefused, match="damaged"):
            opened.read("resources/zeros.bin")
        assert opened.produced <= 1000


def test_the_limits_count_the_bytes_produced(tmp_path, monkeypatch):
    """Every read counts (one entry bound a thousand times in an SSD is read a thousand times), and an entry
    that yields more than it declares is cut off: the standard zip reader stops at the declared size itself,
    so a reader that trusts the data stands in for one that would not."""
    archive = _zip(tmp_path / "a" / "twice.zip", [_entry("a.ssv", b"p" * 1000)])
    with Archive(archive, max_bytes=1500) as opened:
        assert opened.read("a.ssv") == b"p" * 1000
        with pytest.raises(ArchiveRefused, match="entry 'a.ssv' brings the uncompressed size past the limit of 1500"):
            opened.read("a.ssv")
    with Archive(archive) as opened:
        monkeypatch.setattr(zipfile.ZipFile, "open", lambda self, info: io.BytesIO(b"p" * 1001))
        with pytest.raises(ArchiveRefused, match="entry 'a.ssv' holds more than the 1000 bytes it declares"):
            opened.extract(tmp_path / "box" / "dest")
    assert not (tmp_path / "box" / "dest" / "a.ssv").exists()


def test_an_entry_that_shares_its_data_with_another_is_refused(tmp_path):
    archive = _zip(tmp_path / "a" / "overlap.zip", [_entry("a.txt", b"aaaa"), _entry("b.txt", b"bbbb")])
    raw = bytearray(archive.read_bytes())
    second = raw.rfind(b"PK\x01\x02")  # the central record of b.txt: point it at a.txt's local header
    raw[second + 42:second + 46] = struct.pack("<I", 0)
    archive.write_bytes(bytes(raw))
    _refused("zip", archive, tmp_path / "box" / "dest", "b.txt", "shares its data with entry 'a.txt'")


def test_a_name_that_appears_twice_is_refused(tmp_path):
    with pytest.warns(UserWarning, match="Duplicate name"):
        archive = _ssp(tmp_path / "a" / "twice.ssp", [_entry("SystemStructure.ssd", SSD)])
    _refused("ssp", archive, tmp_path / "box" / "dest", "SystemStructure.ssd", "appears twice")


def test_a_link_already_in_the_destination_does_not_lead_outside(tmp_path):
    archive = _zip(tmp_path / "a" / "through.zip", [_entry("resources/file.txt", b"escaped")])
    dest = tmp_path / "box" / "dest"
    (tmp_path / "box" / "elsewhere").mkdir(parents=True)
    dest.mkdir()
    (dest / "resources").symlink_to(tmp_path / "box" / "elsewhere")
    _refused("zip", archive, dest, "resources/file.txt", f"would be written outside {dest.resolve()}")
    assert not any((tmp_path / "box" / "elsewhere").iterdir())


def test_an_entity_expansion_in_the_ssd_is_refused(tmp_path):
    archive = _ssp(tmp_path / "a" / "laughs.ssp", ssd=LAUGHS)
    _refused("ssp", archive, tmp_path / "box" / "dest", "SystemStructure.ssd", "has a document type declaration")


def test_an_external_entity_in_a_model_description_is_refused(tmp_path, vehicle):
    secret = tmp_path / "secret.txt"
    secret.write_text(SECRET)

    def external(md: bytes) -> bytes:
        head, _, rest = md.partition(b"?>")
        rest = rest.replace(b'description="', b'description="&secret;', 1)
        return head + b"?>\n" + f'<!DOCTYPE fmiModelDescription [<!ENTITY secret SYSTEM "file://{secret}">]>'.encode() + rest

    archive = _fmu(vehicle, tmp_path / "a" / "external.fmu", edit=external)
    assert b"<!ENTITY secret SYSTEM" in zipfile.ZipFile(archive).read("modelDescription.xml")
    error = _refused("fmu", archive, tmp_path / "box" / "dest", "modelDescription.xml",
                     "has a document type declaration")
    assert SECRET not in str(error)
    with pytest.raises(ArchiveRefused, match="document type declaration"):
        railrough_build(archive)  # the local backend's reading of the model description


def test_xml_without_a_doctype_parses_and_broken_xml_is_refused():
    assert parse_xml(SSD, "a.ssp", "SystemStructure.ssd").get("name") == "crafted"
    with pytest.raises(ArchiveRefused, match=r"^a.ssp: entry 'x.ssv' is not well-formed XML"):
        parse_xml(b"<a>", "a.ssp", "x.ssv")
    with pytest.raises(ArchiveRefused, match="document type declaration"):
        parse_xml(b'<!DOCTYPE a SYSTEM "http://example.invalid/a.dtd"><a/>', "a.ssp", "x.ssv")


def test_a_model_identifier_that_is_a_path_is_refused(tmp_path, vehicle):
    archive = _fmu(vehicle, tmp_path / "a" / "ident.fmu",
                   edit=lambda md: md.replace(b'modelIdentifier="VehicleCreepage"', b'modelIdentifier="../../evil"'))
    with pytest.raises(FmuRefused, match=r"^crafted: .* has the modelIdentifier '\.\./\.\./evil', which is not a C"):
        FmuSlave("crafted", archive, tmp_path / "unzipped")


def test_nothing_loaded_is_unpickled_or_evaluated():
    """No module imports a deserialiser that runs code, calls eval/exec/compile, or loads numpy files with pickles:
    scenarios are TOML, systems XML and JSON, checkpoints and FMU states JSON and raw numbers."""
    root = Path(__file__).parents[2]
    unsafe_modules = {"pickle", "cPickle", "dill", "cloudpickle", "marshal", "shelve", "yaml", "joblib", "jsonpickle"}
    found = []
    for folder in ("components", "fmus", "orchestrator", "railrough"):
        for path in sorted((root / folder).rglob("*.py")):
            for node in ast.walk(ast.parse(path.read_text())):
                if isinstance(node, (ast.Import, ast.ImportFrom)):
                    names = [a.name for a in node.names] + ([node.module] if getattr(node, "module", None) else [])
                    found += [f"{path.name}: import {n}" for n in names if n.split(".")[0] in unsafe_modules]
                elif isinstance(node, ast.Call):
                    func = getattr(node.func, "id", getattr(node.func, "attr", ""))
                    # the builtins (a bare name), not e.g. re.compile
                    if isinstance(node.func, ast.Name) and func in ("eval", "exec", "compile", "__import__"):
                        found.append(f"{path.name}: {func}()")
                    owner = getattr(getattr(node.func, "value", None), "id", "")
                    if owner in ("np", "numpy") and func == "load" and not any(k.arg == "allow_pickle" and getattr(k.value, "value", None) is False
                                                  for k in node.keywords):
                        found.append(f"{path.name}: load() without allow_pickle=False")
    assert found == []


# ----------------------------------------------------------- in the CLI ----

@pytest.mark.slow
def test_the_cli_prints_a_refused_archive_as_one_line_and_exits_1(tmp_path, capsys, small_scenario, vehicle):
    ssp, entry, _ = _craft("ssp", "dotdot", tmp_path, vehicle)
    assert main(["run", str(ssp), "--out", str(tmp_path / "o"), "--quiet", "--no-plots"]) == 1
    out = capsys.readouterr().out
    assert out.count("\n") == 1 and out.startswith(f"railrough run: archive refused: {ssp}: entry {entry!r} has a '..' part")

    # An FMU inside a well-formed SSP: refused when its component is opened.
    good = export_ssp(_scenario(small_scenario, tmp_path), tmp_path / "good.ssp")
    crafted, entry, _ = _craft("fmu", "symlink", tmp_path, vehicle)
    nested = tmp_path / "nested.ssp"
    with zipfile.ZipFile(good) as src, zipfile.ZipFile(nested, "w", zipfile.ZIP_DEFLATED) as dst:
        for info in src.infolist():
            data = crafted.read_bytes() if info.filename == "resources/VehicleCreepage.fmu" else src.read(info)
            dst.writestr(info.filename, data)
    assert main(["run", str(nested), "--out", str(tmp_path / "o2"), "--quiet", "--no-plots"]) == 1
    out = capsys.readouterr().out
    assert out.count("\n") == 1 and out.startswith("railrough run: archive refused: ") and "VehicleCreepage.fmu: entry " \
        f"{entry!r} is a symbolic link; refused" in out
    assert not (tmp_path / "o2" / "records.bin").exists()


# ------------------------------------------------------ normal archives ----

def _scenario(small_scenario, tmp_path: Path) -> Path:
    scen = tmp_path / "s.toml"
    scen.write_text(small_scenario(seed=3, passages=20000, block=10000))
    return scen


def test_built_fmus_extract_whole(tmp_path, fmu_dir):
    for fmu in sorted(fmu_dir.glob("*.fmu")):
        dest = extract(fmu, tmp_path / fmu.stem)
        with zipfile.ZipFile(fmu) as zf:
            for info in zf.infolist():
                if not info.is_dir():
                    assert (dest / info.filename).read_bytes() == zf.read(info)


@pytest.mark.slow
def test_a_normal_ssp_still_extracts_and_runs(tmp_path, small_scenario):
    ssp = export_ssp(_scenario(small_scenario, tmp_path), tmp_path / "system.ssp")
    system = read_system(ssp, tmp_path / "x")
    assert {c.name for c in system.components} == {"store", "track", "contact", "vehicle", "wheelset"}
    assert all(Path(c.fmu).is_relative_to(tmp_path / "x") and Path(c.fmu).is_file() for c in system.components)
    result = run(ssp, tmp_path / "o", backend="fmu", quiet=True, plots=False)
    assert result.finished
    unzipped = tmp_path / "o" / "unzipped" / "vehicle"
    assert (unzipped / "modelDescription.xml").exists() and (unzipped / "binaries").is_dir()
