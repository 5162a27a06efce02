"""Messages a user reads: labels cut at word boundaries, wall time named as such (users issue)."""

from __future__ import annotations

from venosus.cli.fetal import short_label


def test_progress_label_is_cut_at_a_word_boundary():
    name = "raised end-diastolic pressure (A wave +3 mmHg over the reference)"
    label = short_label(name)
    assert len(label) <= 40 and label.endswith("\u2026")
    assert name.startswith(label[:-1]) and name[len(label) - 1] == " "  # the cut falls before a space
    assert short_label("reference 36 weeks") == "reference 36 weeks"
