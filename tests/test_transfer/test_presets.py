from importlib.resources import files

import pytest

from transfer import Hand, InvalidHand, load_hand
from transfer.presets import hand_from_dict, hand_to_dict, hand_to_toml


def shipped():
    return files("scalegrasp.data") / "hands" / "thesis.toml"


def test_shipped_thesis_preset_equals_code_default():
    assert load_hand(str(shipped())) == Hand.thesis()


def test_round_trip_toml_and_dict(tmp_path):
    hand = Hand.thesis()
    p = tmp_path / "h.toml"
    p.write_text(hand_to_toml(hand))
    assert load_hand(p) == hand
    assert hand_from_dict(hand_to_dict(hand)) == hand


def test_l_r_defaults_to_open_fingertip_distance(tmp_path):
    text = shipped().read_text().replace("l_r_mm = 224.0\n", "")
    p = tmp_path / "h.toml"
    p.write_text(text)
    assert load_hand(p).l_r_mm == pytest.approx(224.0)


@pytest.mark.parametrize(
    ("edit", "match"),
    [
        (("d_tip_mm = 10.0", "d_tip_mm = \"ten\""), r"h\.toml: `d_tip_mm` must be a number"),
        (("d_tip_mm = 10.0", "d_tip = 10.0"), r"unknown key\(s\) \['d_tip'\]"),
        (("side = 1\n", "side = 2\n"), r"\[\[fingers\]\] #2: `side` must be -1"),
        (("width_mm = 44.0", "width_mm = -1.0"), "palm_width_mm"),
        (('spcm_modes = ["compliant", "locked", "position"]\nk_theta_scale = 1.0',
          'spcm_modes = ["locked", "locked", "position"]\nk_theta_scale = 1.0'), "#1: SPCM needs"),
        (("[palm]", "[palm"), "h.toml: invalid TOML"),
        (("[palm]\nwidth_mm = 44.0\ndepth_mm = 60.0", "palm = 3"), r"\[palm\]: expected a table"),
    ],
)
def test_errors_name_file_and_key(tmp_path, edit, match):
    text = shipped().read_text()
    assert edit[0] in text
    p = tmp_path / "h.toml"
    p.write_text(text.replace(edit[0], edit[1], 1))
    with pytest.raises(InvalidHand, match=match):
        load_hand(p)


def test_missing_file():
    with pytest.raises(InvalidHand, match="cannot read hand preset"):
        load_hand("/nonexistent/hand.toml")


def test_shipped_ch2_preset_equals_code_and_named_presets_resolve(tmp_path):
    from transfer.presets import hand_from_arg

    assert load_hand(str(files("scalegrasp.data") / "hands" / "thesis-ch2.toml")) == (
        Hand.thesis_ch2())
    assert hand_from_arg(None) == Hand.thesis()
    assert hand_from_arg(None, default="thesis-ch2") == Hand.thesis_ch2()
    assert hand_from_arg("thesis-ch2").d_tip_mm == 6.0
    path = tmp_path / "h.toml"
    path.write_text(hand_to_toml(Hand.thesis_ch2()))
    assert hand_from_arg(str(path)) == Hand.thesis_ch2()
    with pytest.raises(InvalidHand, match="unknown hand .no-such-hand.: neither a preset"):
        hand_from_arg("no-such-hand")


def test_hand_arg_names_a_missing_file():
    from transfer.presets import hand_from_arg

    with pytest.raises(InvalidHand, match="cannot read hand preset"):
        hand_from_arg("/no/h.toml")
