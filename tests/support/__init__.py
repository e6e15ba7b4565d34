"""Test helpers shared across areas: a live service (``live_server``) and a browser (``browser``)."""
