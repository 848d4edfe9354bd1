"""Package data: the bundled study files (YAML). Installed as ``bipedcli.configs.studies``; found by name
(``biped study studies/terrain.yaml``) through ``config.bundled_config``."""
