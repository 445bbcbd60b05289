"""A configuration bundle carries every config file by value: a worker reads what the
campaign shipped, a setting changes one key of one file, and a bad key is named."""
import hashlib

import pytest

from bt_executor.common.config_bundle import ConfigBundle, ConfigSettingError, parse_value
from bt_executor.common.paths import config_dir, config_file, config_folder
from bt_executor.mission.mission_config import load_mission_config


def test_the_shipped_bundle_holds_every_config_file_with_its_sha256():
    bundle = ConfigBundle.shipped()
    assert set(bundle.files) == {path.name for path in config_dir().glob("*.yaml")} >= {"mission.yaml", "sim.yaml"}
    assert bundle.sha256()["mission.yaml"] == hashlib.sha256(config_file("mission.yaml").read_bytes()).hexdigest()


def test_in_use_the_loaders_read_the_bundle_not_the_disk(tmp_path):
    shipped = config_file("mission.yaml")
    bundle = ConfigBundle.shipped().with_setting("mission.approach_tag.cruise_speed", 0.2)
    with bundle.in_use() as folder:
        assert config_file("mission.yaml") == folder / "mission.yaml" != shipped
        assert load_mission_config().approach_tag.cruise_speed == pytest.approx(0.2)
    assert config_file("mission.yaml") == shipped
    assert load_mission_config().approach_tag.cruise_speed == pytest.approx(0.30)
    assert not folder.exists(), "the extracted files go with the block"


def test_a_setting_changes_one_file_and_its_hash_only():
    shipped = ConfigBundle.shipped()
    changed = shipped.with_setting("mission.approach_tag.cruise_speed", 0.2)
    differing = {name for name, digest in changed.sha256().items() if shipped.sha256()[name] != digest}
    assert differing == {"mission.yaml"}


@pytest.mark.parametrize("key, words", [
    ("nosuchfile.a.b", "expected <file>.<key> with <file> one of arm, base"),
    ("mission", "expected <file>.<key>"),
    ("mission.approach_tag.cruise_sped", "config/mission.yaml has no key approach_tag.cruise_sped"),
    ("mission.no_section.cruise_speed", "config/mission.yaml has no section no_section"),
    ("mission.approach_tag", "config/mission.yaml's approach_tag is a section, not a value"),
])
def test_a_setting_for_no_value_is_refused_naming_it(key, words):
    with pytest.raises(ConfigSettingError, match="^" + key.replace(".", r"\.") + ": ") as error:
        ConfigBundle.shipped().with_setting(key, 1.0)
    assert words in str(error.value)


def test_values_read_as_yaml():
    assert parse_value("0.20") == 0.2 and parse_value("true") is True and parse_value("4") == 4
    assert parse_value("fast") == "fast"


def test_config_folder_nests_and_restores(tmp_path):
    with config_folder(tmp_path / "a"):
        with config_folder(tmp_path / "b"):
            assert config_dir() == tmp_path / "b"
        assert config_dir() == tmp_path / "a"
    assert config_dir() != tmp_path / "a"
