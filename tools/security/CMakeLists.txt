# slict_security: makes the DDS Security files of a deployment (a CA, an identity per process, the signed
# governance and permissions) with the openssl command line tool; a shell script, installed to bin/.
install(PROGRAMS slict_security DESTINATION ${CMAKE_INSTALL_BINDIR})
