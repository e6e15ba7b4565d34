"""The API's routers: thin layers over ``quadtune.store`` and ``quadtune.jobs``."""
