# built in clients/CMakeLists via proto; see tests/python
