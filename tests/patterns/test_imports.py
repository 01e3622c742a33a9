import subprocess
import sys


def test_kernels_import_nothing_of_the_package_above():
    code = (
        "import sys; import wetgranular.patterns._kernels; "
        "bad = [m for m in sys.modules if m.split('.')[0] in ('xarray', 'matplotlib', 'pint', "
        "'typer')]; print(bad)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"
