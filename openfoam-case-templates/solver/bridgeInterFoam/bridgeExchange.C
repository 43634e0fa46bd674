/*---------------------------------------------------------------------------*\
    bridge: coupled CFD-DEM. Part of the bridgeInterFoam solver, which is
    built against OpenFOAM v1912.
-------------------------------------------------------------------------------
License
    This program is free software: you can redistribute it and/or modify it
    under the terms of the GNU General Public License as published by the
    Free Software Foundation, either version 3 of the License, or (at your
    option) any later version.

    This program is distributed in the hope that it will be useful, but
    WITHOUT ANY WARRANTY; without even the implied warranty of
    MERCHANTABILITY or FITNESS FOR A PARTICULAR PURPOSE.  See the GNU General
    Public License for more details.

    You should have received a copy of the GNU General Public License along
    with this program.  If not, see <http://www.gnu.org/licenses/>.

\*---------------------------------------------------------------------------*/

#include "bridgeExchange.H"
#include "IOstreams.H"
#include "Pstream.H"
#include "OSspecific.H"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <sstream>
#include <csignal>
#include <sys/stat.h>

// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::bridgeExchange::bridgeExchange(const fileName& dir, const label nCells)
:
    dir_(dir),
    fileDir_
    (
        Pstream::parRun()
      ? dir/("processor" + Foam::name(Pstream::myProcNo()))
      : dir
    ),
    nCells_(nCells)
{
    if (Pstream::parRun())
    {
        mkDir(fileDir_);
    }
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

bool Foam::bridgeExchange::has(const word& name) const
{
    struct stat st;
    return ::stat((fileDir_/name).c_str(), &st) == 0;
}


void Foam::bridgeExchange::fail(const std::string& msg, int status)
{
    std::cout.flush();
    std::cout << "ERROR " << msg << std::endl;
    std::cerr << "ERROR " << msg << std::endl;
    if (out_.is_open())
    {
        out_ << "error " << msg << '\n';
        out_.flush();
    }
    std::exit(status);
}


void Foam::bridgeExchange::open()
{
    if (!Pstream::master())
    {
        return;
    }
    const char* names[2] = {"to_foam", "from_foam"};
    for (const char* n : names)
    {
        const fileName p(dir_/n);
        struct stat st;
        if (::stat(p.c_str(), &st) != 0)
        {
            fail("missing FIFO " + p + " (the driver creates both FIFOs with mkfifo)");
        }
        if (!S_ISFIFO(st.st_mode))
        {
            fail(p + " is not a FIFO");
        }
    }

    // A vanished driver must give an error status, not a silent SIGPIPE
    std::signal(SIGPIPE, SIG_IGN);

    // Same order as the driver: to_foam first, then from_foam
    in_.open((dir_/"to_foam").c_str());
    if (!in_.is_open())
    {
        fail("cannot open " + (dir_/"to_foam") + ": " + std::strerror(errno));
    }
    out_.open((dir_/"from_foam").c_str());
    if (!out_.is_open())
    {
        fail("cannot open " + (dir_/"from_foam") + ": " + std::strerror(errno));
    }
}


Foam::bridgeExchange::command Foam::bridgeExchange::next(label& k)
{
    // The master reads the command; -1 stands for stop on the other ranks
    label code = -1;
    if (Pstream::master())
    {
        code = (readCommand(k) == STOP) ? -1 : k;
    }
    Pstream::scatter(code);
    if (code < 0)
    {
        return STOP;
    }
    k = code;
    return STEP;
}


Foam::bridgeExchange::command Foam::bridgeExchange::readCommand(label& k)
{
    std::string line;
    while (true)
    {
        if (!std::getline(in_, line))
        {
            fail("end of input on " + (dir_/"to_foam") + " without 'stop'", 3);
        }
        // tolerate CR and surrounding blanks, skip empty lines
        const auto b = line.find_first_not_of(" \t\r");
        if (b == std::string::npos) continue;
        const auto e = line.find_last_not_of(" \t\r");
        line = line.substr(b, e - b + 1);
        break;
    }

    std::istringstream is(line);
    std::string cmd;
    is >> cmd;
    if (cmd == "stop")
    {
        return STOP;
    }
    if (cmd == "step")
    {
        long long kk;
        std::string rest;
        if ((is >> kk) && !(is >> rest))
        {
            k = label(kk);
            return STEP;
        }
    }
    fail("bad command line '" + line + "' (expected 'step K' or 'stop')", 2);
}


void Foam::bridgeExchange::readRaw
(
    const word& name,
    double* data,
    std::size_t n
) const
{
    const fileName p(fileDir_/name);
    std::ifstream is(p.c_str(), std::ios::binary);
    if (!is.is_open())
    {
        const_cast<bridgeExchange&>(*this).fail("cannot open " + p);
    }
    is.seekg(0, std::ios::end);
    const std::streamoff sz = is.tellg();
    const std::streamoff want = std::streamoff(n*sizeof(double));
    if (sz != want)
    {
        std::ostringstream m;
        m << "bad size of " << p << ": " << sz << " bytes, expected " << want
          << " (" << n << " float64 values, " << nCells_ << " cells)";
        const_cast<bridgeExchange&>(*this).fail(m.str());
    }
    is.seekg(0, std::ios::beg);
    is.read(reinterpret_cast<char*>(data), want);
    if (is.gcount() != want)
    {
        const_cast<bridgeExchange&>(*this).fail("short read of " + p);
    }
}


void Foam::bridgeExchange::writeRaw
(
    const word& name,
    const double* data,
    std::size_t n
) const
{
    const fileName p(fileDir_/name);
    const fileName tmp(p + ".tmp");
    {
        std::ofstream os(tmp.c_str(), std::ios::binary | std::ios::trunc);
        os.write(reinterpret_cast<const char*>(data), n*sizeof(double));
        os.close();
        if (!os)
        {
            const_cast<bridgeExchange&>(*this).fail("cannot write " + tmp);
        }
    }
    if (std::rename(tmp.c_str(), p.c_str()) != 0)
    {
        const_cast<bridgeExchange&>(*this).fail
        (
            "cannot rename " + tmp + " to " + p + ": " + std::strerror(errno)
        );
    }
}


void Foam::bridgeExchange::read(const word& name, scalarField& f) const
{
    f.setSize(nCells_);
    readRaw(name, f.data(), std::size_t(nCells_));
}


void Foam::bridgeExchange::read(const word& name, vectorField& f) const
{
    static_assert(sizeof(vector) == 3*sizeof(double), "vector is not 3 doubles");
    f.setSize(nCells_);
    readRaw(name, reinterpret_cast<double*>(f.data()), 3*std::size_t(nCells_));
}


void Foam::bridgeExchange::write(const word& name, const scalarField& f) const
{
    writeRaw(name, f.cdata(), std::size_t(f.size()));
}


void Foam::bridgeExchange::write(const word& name, const vectorField& f) const
{
    writeRaw
    (
        name,
        reinterpret_cast<const double*>(f.cdata()),
        3*std::size_t(f.size())
    );
}


void Foam::bridgeExchange::done(const label k)
{
    // Every rank has written its outputs once this reduction returns
    label ranks = 1;
    reduce(ranks, sumOp<label>());
    if (!Pstream::master())
    {
        return;
    }
    out_ << "done " << k << '\n';
    out_.flush();
    if (!out_)
    {
        fail("cannot write to " + (dir_/"from_foam"), 4);
    }
}


// ************************************************************************* //
