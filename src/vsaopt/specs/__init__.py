"""What a study needs, as data: the specifications the settings (vsaopt.config) build and the
studies (vsaopt.studies) run, below both so that config imports no study."""
