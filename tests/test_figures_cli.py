"""`python -m gravalign figures` writes every figure as PNG and PDF, without Jupyter."""
import pathlib
import subprocess
import sys


def test_figures_cli_writes_png_and_pdf(tmp_path):
    r = subprocess.run([sys.executable, "-m", "gravalign", "figures", "--out", str(tmp_path), "--hours", "1",
                        "--N", "30", "--json"], capture_output=True, text=True, check=True)
    names = {p.name for p in pathlib.Path(tmp_path).iterdir()}
    for stem in ("fig1_conditioning", "fig2_errors_g", "fig3_errors_dq", "fig4_errors_beta", "fig5_sigma_g",
                 "fig6_sigma_dq", "fig7_sigma_beta", "extra_observability_vs_latitude",
                 "extra_linearisation_check", "extra_schuler_loop"):
        assert f"{stem}.png" in names and f"{stem}.pdf" in names
        assert (tmp_path / f"{stem}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert (tmp_path / f"{stem}.pdf").read_bytes()[:5] == b"%PDF-"
    assert "wrote fig1_conditioning" in r.stderr          # progress is shown
