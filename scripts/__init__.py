"""The commands' implementations (``monopile-cmg <command>``; each module's ``main(argv)``).

Installed as ``gyro_env.scripts``; each file also runs as ``python scripts/<name>.py``.
"""
