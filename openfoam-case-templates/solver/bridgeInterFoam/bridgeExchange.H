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

Class
    Foam::bridgeExchange

Description
    Blocking exchange with the bridge driver through two named pipes and raw
    native-endian float64 files in one exchange directory (see PROTOCOL.md):

        <dir>/to_foam     driver -> solver lines: "step K" or "stop"
        <dir>/from_foam   solver -> driver lines: "done K" or "error ..."

    Any protocol or size error prints "ERROR ..." and exits non-zero.

    In parallel (-parallel, a decomposed case) only the master rank opens the
    FIFOs; it passes each command on to the other ranks and answers "done K"
    once every rank has written its outputs. Every rank reads and writes its
    own cells' .bin files (local cell order) in <dir>/processor<N>.

SourceFiles
    bridgeExchange.C

\*---------------------------------------------------------------------------*/

#ifndef bridgeExchange_H
#define bridgeExchange_H

#include "fileName.H"
#include "scalarField.H"
#include "vectorField.H"

#include <fstream>
#include <string>

namespace Foam
{

class bridgeExchange
{
    //- Exchange directory (the FIFOs)
    fileName dir_;

    //- This rank's .bin files: dir_ in serial, dir_/processor<N> in parallel
    fileName fileDir_;

    //- Number of cells (size of every scalar file, a third of every vector file)
    label nCells_;

    //- Command pipe (read end) and answer pipe (write end)
    std::ifstream in_;
    std::ofstream out_;

    //- Read exactly n doubles from dir/name
    void readRaw(const word& name, double* data, std::size_t n) const;

    //- Write n doubles to dir/name (via name.tmp and rename)
    void writeRaw(const word& name, const double* data, std::size_t n) const;

public:

    enum command { STEP, STOP };

private:

    //- Master: block for the next line of to_foam
    command readCommand(label& k);

public:

    bridgeExchange(const fileName& dir, const label nCells);

    const fileName& dir() const { return fileDir_; }

    //- True if dir/name exists
    bool has(const word& name) const;

    //- Open both pipes on the master rank (blocks until the driver has
    //  opened its ends)
    void open();

    //- Block for the next command (the master reads it, every rank gets
    //  it); sets k for STEP
    command next(label& k);

    void read(const word& name, scalarField& f) const;
    void read(const word& name, vectorField& f) const;
    void write(const word& name, const scalarField& f) const;
    void write(const word& name, const vectorField& f) const;

    //- Wait for every rank, then answer "done k" (master)
    void done(const label k);

    //- Print "ERROR msg" (stdout and stderr), answer "error msg" if the
    //  answer pipe is open, exit with the given status
    [[noreturn]] void fail(const std::string& msg, int status = 1);
};

} // End namespace Foam

#endif

// ************************************************************************* //
