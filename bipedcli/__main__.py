from bipedcli.cli.app import main

main()
