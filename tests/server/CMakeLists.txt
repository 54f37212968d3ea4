# Server tests over real sockets (docs/server.md).
