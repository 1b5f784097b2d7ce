"""The plugin is rebuilt when the CPU level it is built for changes (GRANMIX_PLUGIN_MARCH),
and never fuses multiply-adds, so builds for different CPUs give the same numbers."""
from granmix.engines.lammps import plugin


def test_a_build_for_another_cpu_level_is_stale(tmp_path, monkeypatch):
    lib = tmp_path / "build" / "granmix_bridge.so"
    monkeypatch.setattr(plugin, "library_path", lambda: lib)
    monkeypatch.setenv("GRANMIX_PLUGIN_MARCH", "native")
    assert not plugin.up_to_date()                            # nothing built yet
    lib.parent.mkdir()
    lib.write_bytes(b"\x7fELF")                               # newer than every source
    assert not plugin.up_to_date()                            # no record of its flags: rebuild
    lib.with_suffix(".flags").write_text(" ".join(plugin.arch_flags()) + "\n")
    assert plugin.up_to_date()
    monkeypatch.setenv("GRANMIX_PLUGIN_MARCH", "x86-64-v3")
    assert not plugin.up_to_date()
    assert plugin.arch_flags() == ["-ffp-contract=off", "-march=x86-64-v3"]
    monkeypatch.setenv("GRANMIX_PLUGIN_MARCH", "none")
    assert plugin.arch_flags() == ["-ffp-contract=off"]
