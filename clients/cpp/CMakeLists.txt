# The C++ client: RemoteEnv, an Env whose calls go over the socket.
liftgym_add_library(liftgym_client client
  SOURCES src/client.cc
  PUBLIC_LIBS liftgym::wire liftgym::env cppzmq)
