from servoaxis.cli import main

raise SystemExit(main())
