"""The measurement is theory-free: importing shearband.modes pulls in no theory or TDGL."""

import subprocess
import sys


def test_modes_modules_import_no_theory_and_no_tdgl():
    code = (
        "import sys, importlib\n"
        "for m in ['shearband.modes', 'shearband.modes.series', 'shearband.modes.fluctuation',"
        " 'shearband.modes.seeded', 'shearband.modes.ensemble', 'shearband.modes.synthetic',"
        " 'shearband.modes.slow_rate', 'shearband.modes.branches']:\n"
        "    importlib.import_module(m)\n"
        "bad = [m for m in sys.modules if m.startswith(('shearband.theory', 'shearband.tdgl'))]\n"
        "print(bad)\n"
        "assert not bad, bad\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr
