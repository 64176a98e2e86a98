"""Plugin discovery through entry points: built-ins are registered like third parties, a third-party
package adds a kernel, clashes and broken plugins are reported with the distribution's name."""
import os
import subprocess
import sys
import types

import pytest

from sphframe.interfaces import Kernel, PluginConfig
from sphframe.registry import PluginError, Registry, _register_module, build_registry, hookimpl


def test_builtins_come_from_the_sphframe_distribution(registry):
    for family, names in {"kernel": {"quadratic", "cubic_spline", "wendland_c2"},
                          "viscosity": {"artificial", "laminar", "sps"},
                          "boundary": {"repulsive", "dynamic"},
                          "integrator": {"predictor_corrector", "symplectic", "verlet"}}.items():
        assert names <= set(registry.names(family))
        for n in names:
            assert registry.plugins[family][n].source.startswith("sphframe ")


def test_third_party_package_is_discovered(registry):
    info = registry.plugins["kernel"].get("lucy")
    assert info is not None, "install it: pip install -e tests/demo_plugin_dist"
    assert info.source.startswith("sphframe-demo-plugin")


def test_plugins_command_lists_it_with_source_and_fields():
    out = subprocess.run([sys.executable, "-m", "sphframe.cli", "plugins"], capture_output=True, text=True)
    assert out.returncode == 0
    assert "lucy" in out.stdout and "sphframe-demo-plugin" in out.stdout
    assert "cs: Smagorinsky constant" in out.stdout and "[default 0.12]" in out.stdout


def test_autoload_can_be_disabled():
    env = dict(os.environ, SPHFRAME_DISABLE_PLUGIN_AUTOLOAD="1")
    out = subprocess.run([sys.executable, "-m", "sphframe.cli", "plugins"], capture_output=True,
                         text=True, env=env)
    assert out.returncode == 0 and "quadratic" in out.stdout and "lucy" not in out.stdout


def _fake_plugin_module(name, cls):
    mod = types.ModuleType(name)

    @hookimpl
    def sphframe_register(registry):
        registry.register(cls)

    mod.sphframe_register = sphframe_register
    return mod


def test_duplicate_name_is_reported_with_both_distributions():
    import pluggy
    from typing import Literal

    from sphframe.registry import _Specs

    class QConfig(PluginConfig):
        type: Literal["quadratic"] = "quadratic"

    class Impostor(Kernel):
        type_name = "quadratic"
        Config = QConfig

        def sigma(self, dim):
            return 1.0

        def shape_functions(self):
            raise NotImplementedError

    reg = build_registry(autoload=False)
    pm = pluggy.PluginManager("sphframe")
    pm.add_hookspecs(_Specs)
    _register_module(pm, reg, _fake_plugin_module("impostor_mod", Impostor), "evil-physics 6.6")
    assert reg.get("kernel", "quadratic") is not Impostor  # the first one stays
    assert any("evil-physics 6.6" in p and "sphframe" in p and "quadratic" in p for p in reg.problems)


def test_broken_plugin_does_not_stop_the_others():
    import pluggy

    from sphframe.registry import _Specs

    mod = types.ModuleType("broken_mod")

    @hookimpl
    def sphframe_register(registry):
        raise RuntimeError("boom")

    mod.sphframe_register = sphframe_register
    reg = Registry()
    pm = pluggy.PluginManager("sphframe")
    pm.add_hookspecs(_Specs)
    _register_module(pm, reg, mod, "broken-dist 0.1")
    import sphframe_plugins.kernels as good

    _register_module(pm, reg, good, "sphframe 0.1.0")
    assert "quadratic" in reg.names("kernel")
    assert any("broken-dist 0.1" in p and "boom" in p for p in reg.problems)


def test_a_misspelt_hook_is_reported():
    import pluggy

    from sphframe.registry import _Specs

    mod = types.ModuleType("typo_mod")

    @hookimpl
    def sphframe_registr(registry):  # typo
        pass

    mod.sphframe_registr = sphframe_registr
    reg = Registry()
    pm = pluggy.PluginManager("sphframe")
    pm.add_hookspecs(_Specs)
    _register_module(pm, reg, mod, "typo-dist 1.0")
    assert any("typo-dist 1.0" in p for p in reg.problems)


def test_config_model_must_carry_the_type_tag():
    class BadConfig(PluginConfig):
        pass

    class Bad(Kernel):
        type_name = "bad"
        Config = BadConfig

        def sigma(self, dim):
            return 1.0

        def shape_functions(self):
            raise NotImplementedError

    with pytest.raises(PluginError, match="Literal\\['bad'\\]"):
        Registry().register(Bad)


def test_third_party_kernel_runs_an_experiment(tmp_path):
    """The demo package's kernel drives a short still-water run through the ordinary config path."""
    from sphframe.experiment.config import make_experiment
    from sphframe.run.simulation import Simulation

    exp = make_experiment(name="lucy", dx=0.02, kernel={"type": "lucy"}, viscosity={"type": "artificial"},
                          boundary={"type": "dynamic"},
                          scene=[{"type": "tank", "lower": [0, 0], "upper": [0.2, 0.3]},
                                 {"type": "fluid_block", "lower": [0, 0], "upper": [0.2, 0.2]}],
                          time={"end": 0.02}, output={"path": str(tmp_path / "lucy.h5")})
    sim = Simulation(exp)
    result = sim.run()
    assert result.status == "completed" and result.steps > 10
    assert type(sim.kernel).__module__ == "sphframe_demo_plugin"


# ---- clashes drop only the clashing name ---------------------------------------------------------
def _kernel_class(name, module):
    from typing import Literal

    config = type(f"{name}_config", (PluginConfig,), {"__annotations__": {"type": Literal[name]},
                                                      "type": name, "__module__": module})

    class K(Kernel):
        type_name = name
        Config = config

        def sigma(self, dim):
            return 1.0

        def shape_functions(self):
            raise NotImplementedError

    K.__module__ = module
    return K


def _module_registering(name, classes):
    mod = types.ModuleType(name)

    @hookimpl
    def sphframe_register(registry):
        for cls in classes:
            registry.register(cls)

    mod.sphframe_register = sphframe_register
    return mod


def test_a_clash_drops_only_the_clashing_name():
    """Two third-party distributions both register kernel 'shared'; each has another plugin too.
    The first keeps 'shared', the second loses only that name, and the problem names both."""
    import pluggy

    from sphframe.registry import _Specs

    first = [_kernel_class("shared", "alpha_mod"), _kernel_class("alpha_only", "alpha_mod")]
    second = [_kernel_class("shared", "beta_mod"), _kernel_class("beta_only", "beta_mod")]
    reg = build_registry(autoload=False)
    pm = pluggy.PluginManager("sphframe")
    pm.add_hookspecs(_Specs)
    _register_module(pm, reg, _module_registering("alpha_mod", first), "alpha-physics 1.0")
    _register_module(pm, reg, _module_registering("beta_mod", second), "beta-physics 2.0")
    assert reg.get("kernel", "shared") is first[0]  # first registered wins
    assert reg.get("kernel", "alpha_only") is first[1]
    assert reg.get("kernel", "beta_only") is second[1]  # the rest of the clashing package is usable
    assert reg.plugins["kernel"]["beta_only"].source == "beta-physics 2.0"
    clash = [p for p in reg.problems if "shared" in p]
    assert len(clash) == 1 and "alpha-physics 1.0" in clash[0] and "beta-physics 2.0" in clash[0]
    assert not any("beta_only" in p or "alpha_only" in p for p in reg.problems)


def test_builtins_register_before_third_parties():
    """Precedence: sphframe's own modules first (even those an old install does not list as entry
    points: the built-in terms), then third-party entry points in name order."""
    reg = build_registry()
    assert reg.plugins["term"]["xsph"].source.startswith("sphframe ")
    assert reg.plugins["term"]["density_diffusion"].source.startswith("sphframe ")
    for family in reg.plugins.values():  # dict order is registration order: built-ins come first
        sources = [info.source.startswith("sphframe ") for info in family.values()]
        assert sources == sorted(sources, reverse=True)


def test_an_invalid_class_in_a_module_is_skipped_alone():
    import pluggy

    from sphframe.registry import _Specs

    class NoName(Kernel):
        Config = PluginConfig

        def sigma(self, dim):
            return 1.0

        def shape_functions(self):
            raise NotImplementedError

    good = _kernel_class("gamma_ok", "gamma_mod")
    reg = Registry()
    pm = pluggy.PluginManager("sphframe")
    pm.add_hookspecs(_Specs)
    _register_module(pm, reg, _module_registering("gamma_mod", [NoName, good]), "gamma-physics 0.3")
    assert reg.get("kernel", "gamma_ok") is good
    assert any("NoName" in p and "gamma-physics 0.3" in p for p in reg.problems)


def test_unknown_type_mentions_the_autoload_switch():
    exp = os.path.join(os.path.dirname(__file__), "..", "examples", "dam_break_2d.yaml")
    env = dict(os.environ, SPHFRAME_DISABLE_PLUGIN_AUTOLOAD="1")
    out = subprocess.run([sys.executable, "-m", "sphframe.cli", "validate", str(exp), "--set", "kernel.type=lucy"],
                         capture_output=True, text=True, env=env)
    assert out.returncode == 2
    assert "unknown type 'lucy'" in out.stderr and "SPHFRAME_DISABLE_PLUGIN_AUTOLOAD is set" in out.stderr


# ---- exceptions from plugin code become one line naming the plugin and its distribution -------------
FAULTY = '''
from typing import Literal
from sphframe import PluginConfig, Viscosity, hookimpl


class FaultyConfig(PluginConfig):
    type: Literal["faulty"] = "faulty"


class Faulty(Viscosity):
    """A viscosity whose build() raises."""
    type_name = "faulty"
    Config = FaultyConfig

    def build(self, ctx):
        raise ValueError("nu must be positive,\\n got -1")


@hookimpl
def sphframe_register(registry):
    registry.register(Faulty)
'''


def _install_fake_distribution(where):
    """A distribution importlib.metadata finds on PYTHONPATH: a module and its dist-info."""
    (where / "faulty_physics.py").write_text(FAULTY)
    info = where / "faulty_physics-1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: faulty-physics\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text("[sphframe]\nfaulty = faulty_physics\n")


@pytest.mark.parametrize("command", [["validate", "--build"], ["run", "-q"]])
def test_a_plugin_build_error_is_one_line_naming_plugin_and_distribution(tmp_path, command):
    _install_fake_distribution(tmp_path)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(tmp_path), os.environ.get("PYTHONPATH", "")]))
    exp = os.path.join(os.path.dirname(__file__), "..", "examples", "dam_break_2d.yaml")
    args = [sys.executable, "-m", "sphframe.cli", *command, exp, "--set", "viscosity.type=faulty",
            "--set", "dx=0.02", "--set", f"output.path={tmp_path / 'out.h5'}"]
    out = subprocess.run(args, capture_output=True, text=True, env=env)
    assert out.returncode == 2, out.stderr
    lines = out.stderr.strip().splitlines()
    assert lines == ["error: viscosity plugin 'faulty' from faulty-physics 1.0: build failed: ValueError: "
                     "nu must be positive, got -1"], out.stderr
    debug = subprocess.run(args + ["--debug"], capture_output=True, text=True, env=env)
    assert debug.returncode == 2
    assert "Traceback" in debug.stderr and "faulty_physics.py" in debug.stderr
    assert debug.stderr.strip().splitlines()[-1] == lines[0]


def test_kernel_check_helper_accepts_good_kernels_and_catches_bad_ones():
    from sphframe.testing import check_kernel
    from sphframe_plugins.kernels import CubicSpline, Quadratic, WendlandC2

    for cls in (Quadratic, CubicSpline, WendlandC2):
        report = check_kernel(cls)
        assert set(report) == {2, 3}
    lucy = build_registry().get("kernel", "lucy")
    check_kernel(lucy)

    class WrongSigma(Quadratic):
        def sigma(self, dim):
            return 1.01 * super().sigma(dim)

    with pytest.raises(AssertionError, match="integrates to 1.01"):
        check_kernel(WrongSigma)

    class WrongSlope(Quadratic):
        def shape_functions(self):
            f, df = super().shape_functions()
            from numba import njit

            @njit(inline="always")
            def df2(q):
                return 1.1 * df(q)

            return f, df2

    with pytest.raises(AssertionError, match="grad_factor"):
        check_kernel(WrongSlope, dims=(2,))
